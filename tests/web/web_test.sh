#!/usr/bin/env bash
# The MCAP logs and the replay viewer, checked by independent readers (CTest web_mcap_and_replay):
#   1. `run --mcap` and `study --mcap` (2 participants, mpc + expert, one trial per gesture) write
#      logs that the official @mcap/core reader reads whole (web/test/check_mcap.mjs);
#   2. a truncated log is reported as truncated and a corrupted one as corrupt, not crashed on;
#   3. `run --mcap` into a missing folder fails with a message and writes nothing;
#   4. the viewers of the run and of the study, in headless Chromium (web/test/replay_browser.mjs):
#      no console error, the robot drawn where the log says at the slider's time, camera and grid
#      panels not blank; screenshots in OUT/.
# Usage: tests/web/web_test.sh CLI OUT
set -euo pipefail
cli=$(realpath "$1")
out=$(realpath -m "$2")
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"  # the CLI's default configs are configs/demo.yaml + configs/tuned.yaml
web=$root/web
if [[ ! -d $web/node_modules/@mcap/core || ! -d $web/node_modules/playwright-core ]]; then
  echo "web_test: $web/node_modules is missing: run scripts/install-deps.sh (npm ci in web/)" >&2
  exit 1
fi
rm -rf "$out"
mkdir -p "$out"
node=(node)
say() { printf 'web_test: %s\n' "$*"; }

say "run --mcap"
"$cli" run --policy mpc --scenario circle --participant 1 --out "$out/run" --mcap "$out/run.mcap" >/dev/null
say "study --mcap (2 participants, mpc and expert)"
one='{circle: 1, follow: 1, left: 1, right: 1, none: 0}'
mkdir -p "$out/no_models"
"$cli" study --policies mpc,expert --models "$out/no_models" --out "$out/study" --mcap \
  --set study.participants=2 --set "study.mpc_trials=$one" --set "study.expert_trials=$one" \
  --set study.workers=2 >/dev/null 2>"$out/study.log"
logs=("$out/run.mcap" "$out"/study/mcap/*.mcap)
[[ ${#logs[@]} -eq 17 ]] || { say "expected 17 MCAP logs, found ${#logs[@]}"; exit 1; }
[[ -f $out/study/replay.html ]] || { say "the study wrote no replay.html"; exit 1; }
grep -q 'href="replay.html"' "$out/study/index.html" || { say "index.html does not link the replay"; exit 1; }

say "every log through @mcap/core"
"${node[@]}" "$web/test/check_mcap.mjs" "${logs[@]}" > "$out/check_mcap.jsonl"
say "a truncated and a corrupted log"
size=$(stat -c %s "$out/run.mcap")
head -c $((size / 2)) "$out/run.mcap" > "$out/truncated.mcap"
"${node[@]}" "$web/test/check_mcap.mjs" --expect-truncated "$out/truncated.mcap" > "$out/truncated.json"
cp "$out/run.mcap" "$out/corrupt.mcap"
printf '\xff\xff\xff\xff' | dd of="$out/corrupt.mcap" bs=1 seek=$((size / 3)) conv=notrunc status=none
if "${node[@]}" "$web/test/check_mcap.mjs" "$out/corrupt.mcap" > "$out/corrupt.json"; then
  say "a corrupted log was accepted"; exit 1
fi
grep -q '"state":"\(corrupt\|invalid\)"' "$out/corrupt.json" || { say "corrupt log: $(cat "$out/corrupt.json")"; exit 1; }

say "run --mcap into a missing folder"
set +e
msg=$("$cli" run --policy mpc --out "$out/run2" --mcap "$out/missing/x.mcap" 2>&1)
code=$?
set -e
[[ $code -eq 1 && $msg == *"does not exist"* && ! -e $out/missing ]] ||
  { say "expected exit 1 naming the missing folder, got $code: $msg"; exit 1; }

say "the viewers in headless Chromium"
"${node[@]}" "$web/test/replay_browser.mjs" --html "$out/run/replay.html" --mcap "$out/run.mcap" \
  --trial 1,circle,mpc --at 0.45 --screenshot "$out/run_replay.png"
"${node[@]}" "$web/test/replay_browser.mjs" --html "$out/study/replay.html" \
  --mcap "$out/study/mcap/mpc_left_p1_t0.mcap" --trial 1,left,mpc,expert --at 0.35 \
  --screenshot "$out/study_replay.png"
say "ok ($(du -h "$out/study/replay.html" | cut -f1) study viewer; screenshots in $out)"
