#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`: clang, ASan + UBSan) and runs each for a while.
# Usage: scripts/fuzz.sh [--seconds N] [--nice] [target ...]
#   targets: fuzz_config fuzz_map fuzz_dataset fuzz_checkpoint fuzz_bvh (default: all), run one after the
#   other, each for N seconds (default 30). The committed seed corpus is fuzz/corpus/<target>/;
#   what a run adds and any crash, leak, timeout or out-of-memory input go under
#   out/fuzz/<target>/ (corpus/, crashes/, log.txt). Exit 1 when any target found something.
#   Reproduce a finding: build/fuzz/fuzz/<target> out/fuzz/<target>/crashes/<file>
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=30
nice_cmd=()
targets=()
while (($#)); do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --nice) nice_cmd=(nice -n 19); shift ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
((${#targets[@]})) || targets=(fuzz_config fuzz_map fuzz_dataset fuzz_checkpoint fuzz_bvh)
[[ "$seconds" =~ ^[0-9]+$ ]] && ((seconds > 0)) || { echo "fuzz: --seconds needs a positive integer" >&2; exit 1; }
scripts/build.sh fuzz "${targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:alloc_dealloc_mismatch=0:allocator_may_return_null=1
export LSAN_OPTIONS=suppressions=$PWD/cmake/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
found=0
summary=()
for t in "${targets[@]}"; do
  out=out/fuzz/$t
  mkdir -p "$out/corpus" "$out/crashes"
  echo "fuzz: $t for ${seconds}s (corpus $out/corpus, seeds fuzz/corpus/$t)"
  limits=(-timeout=20 -rss_limit_mb=4096 -malloc_limit_mb=2048)
  # LibTorch 1.13's unpickler allocates and zero-fills the string a corrupt 32-bit length field
  # announces (up to 4 GB, seconds under ASan) before it finds the data missing and throws, which
  # the loader reports as a corrupt checkpoint; larger lengths fail to allocate at once
  [[ $t == fuzz_checkpoint ]] && limits=(-timeout=120 -rss_limit_mb=6144 -malloc_limit_mb=65536)
  marker=$(mktemp)  # findings of earlier runs stay in crashes/ but are not counted again
  rc=0
  "${nice_cmd[@]}" build/fuzz/fuzz/$t -max_total_time="$seconds" "${limits[@]}" \
    -print_final_stats=1 -artifact_prefix="$out/crashes/" \
    "$out/corpus" "fuzz/corpus/$t" >"$out/log.txt" 2>&1 || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$out/log.txt" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$out/log.txt" | tail -1 | grep -o '[0-9]*' || echo "?")
  # crash-, leak-, timeout-, oom- files; slow-unit- ones are reports, not findings (a loaded
  # machine makes them)
  crashes=$(find "$out/crashes" -type f -newer "$marker" -not -name 'slow-unit-*' | wc -l)
  rm -f "$marker"
  summary+=("$(printf '%-16s %6ss %10s runs  cov %6s  findings %s  rc %s' "$t" "$seconds" "$runs" "$cov" "$crashes" "$rc")")
  if ((rc != 0 || crashes > 0)); then
    found=1
    echo "fuzz: $t FOUND something (exit $rc); the log's end:" >&2
    tail -30 "$out/log.txt" >&2
  fi
done
echo "fuzz: summary (logs and findings under out/fuzz/)"
printf '  %s\n' "${summary[@]}"
exit $found
