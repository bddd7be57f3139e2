# shellcheck shell=bash disable=SC2154  # out, cli, cfg (and fast) come from the sourcing script
# Sourced by scripts/demo.sh (not run on its own).
# collect_one FILE CASE N [--set ...]: N demonstrations of one case only (3 when $fast is 1) into
# $out/FILE, with "$cli" collect "${cfg[@]}" and the given overrides; resumed when rerun, skipped
# when the file is complete.
collect_one() {
  local file=$1 kind=$2 n=$3 resume=() counts="left: 0, right: 0, circle: 0, follow: 0, none: 0"
  shift 3
  [[ ${fast:-0} == 1 ]] && n=3
  counts=${counts/$kind: 0/$kind: $n}
  [[ -d "$out/$file.parts" ]] && resume=(--resume)
  [[ -f "$out/$file" ]] || "$cli" collect "${cfg[@]}" --set "collect.counts={$counts}" "$@" \
    --out "$out/$file" "${resume[@]}"
}
