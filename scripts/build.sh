#!/usr/bin/env bash
# Configures and builds one preset (default: release). Usage: scripts/build.sh [preset] [targets...]
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
shift || true
"$(dirname "$0")/install-deps.sh"
cmake --preset "$preset" >/dev/null
jobs=${G2P_JOBS:-$(nproc)}
cmake --build --preset "$preset" -j "$jobs" ${1:+--target "$@"}
