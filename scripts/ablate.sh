#!/usr/bin/env bash
# The value of each project addition (configs/tuned.yaml), measured: the demo's study trials with
# the addition and without it (the paper's choice instead), everything else as the demo.
#   loop additions (period, lead, speed cap, last.pt): the demo's networks, one setting reverted
#   training additions (mirror, gesture weight, cosine decay, gesture balancing): one net retrained
#   data additions (DART noise, reaction delay, one cruise speed, follow distance): the demo's 480
#   demonstrations recollected with one setting reverted, one net retrained
# Usage: scripts/ablate.sh [DEMO_OUT]   (default out/demo; run scripts/demo.sh DEMO_OUT first).
# Each step resumes; the table at the end is read from the reports' summary.json. ~55 min on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
demo=${1:-out/demo}
cli=build/release/src/apps/gesture2path
[[ -f "$demo/demos.h5" && -d "$demo/runs" ]] || { echo "ablate: run scripts/demo.sh $demo first"; exit 1; }
out="$demo/ablations"
mkdir -p "$out"
cfg=(--config configs/demo.yaml --config configs/tuned.yaml)
# G2P_DEMO_FAST=1: the smoke sizes of scripts/demo.sh (for an out/ made with them)
[[ "${G2P_DEMO_FAST:-0}" == 1 ]] && cfg+=(--config configs/smoke.yaml)
epochs60=(--set train.epochs=60); [[ "${G2P_DEMO_FAST:-0}" == 1 ]] && epochs60=()
start=$(date +%s)

# study NAME MODELS GESTURES [--set ...]: the demo's g2p trials of those gestures (or g2p_all with
# POLICY=g2p_all)
study() {
  local name=$1 models=$2 gestures=$3; shift 3
  local sets=()
  for g in circle follow left right; do
    [[ ",$gestures," == *",$g,"* ]] || sets+=(--set "study.g2p_trials.$g=0")
  done
  "$cli" --log-level warn study "${cfg[@]}" --models "$models" --out "$out/$name" \
    --policies "${POLICY:-g2p}" "${sets[@]}" "$@" >/dev/null
}
# train NAME DATA GESTURES [--set ...] into $out/runs_NAME/<model>
train() {
  local name=$1 data=$2 gestures=$3; shift 3
  local run="$out/runs_$name/${gestures//,/_}" resume=()
  [[ "$gestures" == circle,follow,left,right ]] && run="$out/runs_$name/all"
  [[ -f "$run/last.pt" ]] && resume=(--resume)
  "$cli" --log-level warn train "${cfg[@]}" --data "$data" --gestures "$gestures" --out "$run" \
    "${resume[@]}" "$@" >/dev/null
}
collect() {
  local name=$1; shift
  [[ -f "$out/demos_$name.h5" ]] && return
  local resume=(); [[ -d "$out/demos_$name.h5.parts" ]] && resume=(--resume)
  "$cli" --log-level warn collect "${cfg[@]}" --out "$out/demos_$name.h5" "${resume[@]}" "$@" >/dev/null
}
step() { printf '[%4d s] %s\n' $(( $(date +%s) - start )) "$*"; }

step "the demo's networks with the tuned loop, every gesture (the reference)"
study tuned "$demo/runs" circle,follow,left,right
step "loop: period k (the paper) instead of 1"
study period_k "$demo/runs" circle,follow,left,right --set policy.g2p.period=0
step "loop: no lead (the paper's target p_n + sum delta)"
study no_lead "$demo/runs" circle,follow,left,right --set policy.g2p.lead_steps=0
step "loop: no speed cap"
study no_cap "$demo/runs" circle,follow,left,right --set policy.g2p.speed_cap_factor=0
step "loop: best.pt (the paper's checkpoint rule) instead of last.pt"
study best_pt "$demo/runs" circle,follow,left,right --set study.checkpoint=best.pt

step "training: no mirror (left/right net retrained)"
train no_mirror "$demo/demos.h5" left,right --set train.mirror=false
study no_mirror "$out/runs_no_mirror" left,right
step "training: every window once (gesture_weight 1, left/right net retrained)"
train uniform "$demo/demos.h5" left,right --set train.gesture_weight=1
study uniform "$out/runs_uniform" left,right
step "training: constant learning rate (left/right net retrained)"
train constant_lr "$demo/demos.h5" left,right --set train.lr_final_fraction=1
study constant_lr "$out/runs_constant_lr" left,right
step "training: multi-gesture net without gesture balancing (60 epochs as the demo's)"
train no_balance "$demo/demos.h5" circle,follow,left,right --set train.balance_gestures=false \
  "${epochs60[@]}"
POLICY=g2p_all study no_balance "$out/runs_no_balance" circle,follow,left,right
step "the multi-gesture reference (the demo's net)"
POLICY=g2p_all study tuned_multi "$demo/runs" circle,follow,left,right

step "data: no DART noise (recollected, left/right net retrained)"
collect no_dart --set 'collect.actuation_noise=[0,0]'
train no_dart "$out/demos_no_dart.h5" left,right
study no_dart "$out/runs_no_dart" left,right
step "data: the default operator reaction 0.3-0.8 s (recollected, left/right net retrained)"
collect fast_operator --set 'expert.reaction_delay_s=[0.3,0.8]'
train fast_operator "$out/demos_fast_operator.h5" left,right
study fast_operator "$out/runs_fast_operator" left,right
step "data: cruise speed drawn per demo 0.3-0.4 m/s (recollected, left/right net retrained)"
collect speed_spread --set 'expert.speed_mps=[0.3,0.4]'
train speed_spread "$out/demos_speed_spread.h5" left,right
study speed_spread "$out/runs_speed_spread" left,right
step "data: the default follow distance 1.2-1.5 m (recollected, follow net retrained)"
collect follow_default --set 'expert.follow_distance_m=[1.2,1.5]'
train follow_default "$out/demos_follow_default.h5" follow
study follow_default "$out/runs_follow_default" follow

step "done"
# the table: correct rate per gesture (and collisions) of every variant
/usr/bin/python3 - "$out" <<'PY'
import json, sys, os
out = sys.argv[1]
rows = ["tuned", "period_k", "no_lead", "no_cap", "best_pt", "no_mirror", "uniform", "constant_lr",
        "no_dart", "fast_operator", "speed_spread", "follow_default", "tuned_multi", "no_balance"]
print("| variant | policy | circle | follow | left | right | collisions |")
print("|---|---|---:|---:|---:|---:|---:|")
for r in rows:
    path = os.path.join(out, r, "summary.json")
    if not os.path.exists(path):
        continue
    s = json.load(open(path))["policies"]
    for fam, by in s.items():
        cells = []
        for g in ["circle", "follow", "left", "right"]:
            cells.append("%.0f %%" % (100 * by[g]["correct_rate"]) if g in by else "")
        col = sum(v["collisions"] for v in by.values())
        print("| %s | %s | %s | %d |" % (r, fam, " | ".join(cells), col))
PY
echo "ablations in $out/ ($(( $(date +%s) - start )) s)"
