#!/usr/bin/env bash
# Starts N ranks of one data-parallel `gesture2path train` job on this host (loopback), the way
# torchrun would: RANK, WORLD_SIZE, MASTER_ADDR=127.0.0.1, MASTER_PORT, LOCAL_RANK per rank.
# Rank i logs to LOGDIR/rank<i>.log (rank 0 also to the terminal). When a rank fails the others are
# stopped; the exit status is the first failure's (0 when every rank succeeded).
# Usage: scripts/train_ranks.sh N LOGDIR -- TRAIN_ARGS...
#   e.g. scripts/train_ranks.sh 2 out/ddp -- --config configs/demo.yaml --data out/demo/demos.h5 \
#          --gestures left,right --out out/ddp/run --set train.threads=1
# MASTER_PORT defaults to a free port; G2P_CLI to the release build.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 3 && "$3" == "--" ]] || { sed -n 2,10p "$0"; exit 1; }
n=$1 logdir=$2
shift 3
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "train_ranks: N must be a positive integer, got '$n'" >&2; exit 1; }
cli=${G2P_CLI:-build/release/src/apps/gesture2path}
[[ -x "$cli" ]] || { echo "train_ranks: $cli is not built (scripts/build.sh)" >&2; exit 1; }
port=${MASTER_PORT:-$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')}
mkdir -p "$logdir"
pids=()
for ((r = n - 1; r >= 0; r--)); do
  # rank 0 last, so the others are already retrying when the rendezvous opens
  if ((r == 0)); then
    RANK=0 LOCAL_RANK=0 WORLD_SIZE=$n MASTER_ADDR=127.0.0.1 MASTER_PORT=$port \
      "$cli" train "$@" > >(tee "$logdir/rank0.log") 2>&1 &
  else
    RANK=$r LOCAL_RANK=$r WORLD_SIZE=$n MASTER_ADDR=127.0.0.1 MASTER_PORT=$port \
      "$cli" train "$@" >"$logdir/rank$r.log" 2>&1 &
  fi
  pids+=($!)
done
status=0
while ((${#pids[@]})); do
  # the first rank to finish decides: a failure stops the rest
  wait -n -p done_pid "${pids[@]}" || { s=$?; ((status == 0)) && status=$s; }
  left=()
  for p in "${pids[@]}"; do [[ $p == "$done_pid" ]] || left+=("$p"); done
  pids=("${left[@]}")
  if ((status != 0)) && ((${#pids[@]})); then kill "${pids[@]}" 2>/dev/null || true; fi
done
((status == 0)) && echo "train_ranks: $n ranks finished (logs in $logdir/rank*.log)" ||
  echo "train_ranks: a rank failed with status $status (logs in $logdir/rank*.log)" >&2
exit $status
