#!/usr/bin/env bash
# The lead for issue 20's hard pool, reproduced from a demo's outputs (docs/BENCHMARKS.md,
# session 22): the multi-gesture ensemble with three members instead of two, the gesture balance
# exact (train.balance_exact), and two more data files: 60 circle demonstrations of people who
# raise the arm less (reach 0.62-0.85; the demonstrators' 0.75-1, the hard pool's 0.6-1) and the
# per-gesture follow network's closer follow demonstrations (follow_close.h5). Then the
# multi-gesture policy alone on the demo's hard-pool and held-out studies.
# Usage: scripts/multi3.sh [DEMO_OUT] [PARTICIPANTS]   (default out/demo, 12 = the demo's study;
# run scripts/demo.sh DEMO_OUT first). Writes DEMO_OUT/multi3/; each step resumes.
# ~15 min on 2 cores for 12 participants (14 min 23 s, 2026-12-23; ~4 min more for 36).
set -euo pipefail
cd "$(dirname "$0")/.."
demo=${1:-out/demo}
participants=${2:-12}
cli=build/release/src/apps/gesture2path
for f in demos.h5 none.h5 wave.h5 follow_close.h5; do
  [[ -f "$demo/$f" ]] || { echo "multi3: $demo/$f is missing: run scripts/demo.sh $demo first"; exit 1; }
done
out="$demo/multi3"
mkdir -p "$out"
cfg=(--config configs/demo.yaml --config configs/tuned.yaml)
start=$(date +%s)
step() { printf '[%4d s] %s\n' $(( $(date +%s) - start )) "$*"; }

step "collect: 60 circle demonstrations with a lower reach"
source scripts/collect_one.sh
collect_one circle_lowreach.h5 circle 60 --set collect.seed=7 \
  --set 'scenario.participants.train.reach=[0.62, 0.85]'

for seed in 0 1 2; do
  run="$out/runs/all"; (( seed > 0 )) && run+="/member_$seed"
  step "train: the multi-gesture network ${run#"$out/runs/"} (train.seed $seed)"
  resume=(); [[ -f "$run/last.pt" ]] && resume=(--resume)
  "$cli" train "${cfg[@]}" --config configs/multi.yaml --gestures all --set train.epochs=60 \
    --set train.balance_exact=true --set train.seed=$seed --out "$run" "${resume[@]}" \
    --data "$demo/demos.h5" "$demo/none.h5" "$demo/wave.h5" "$out/circle_lowreach.h5" \
    "$demo/follow_close.h5"
done

for pool in hard eval; do
  step "study: the multi-gesture policy, pool $pool, $participants participants"
  report="$out/report_${pool}_$participants"
  [[ -f "$report/summary.json" ]] || "$cli" --log-level warn study "${cfg[@]}" \
    --models "$out/runs" --policies g2p_all --set study.pool=$pool \
    --set study.participants="$participants" --set study.replay_participants=0 --out "$report"
done

printf '\n=== multi3: correct rate of g2p_all, circle / follow / left / right / none ===\n'
for pool in hard eval; do
  /usr/bin/python3 - "$out/report_${pool}_$participants/summary.json" "$pool" <<'EOF'
import json, sys
p = json.load(open(sys.argv[1]))['policies']['g2p_all']
cases = ['circle', 'follow', 'left', 'right', 'none']
rates = ' / '.join('%.0f' % (100 * p[c]['correct_rate']) for c in cases)
collisions = sum(p[c].get('collisions', 0) for c in cases)
print('  %-5s %s %%  collisions %s  (%s)' % (sys.argv[2], rates, collisions, sys.argv[1]))
EOF
done
echo "outputs in $out/ ($(( $(date +%s) - start )) s)"
