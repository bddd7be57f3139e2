#!/usr/bin/env bash
# The test command: installs what is missing, configures, builds and runs every test.
# Usage: scripts/test.sh [preset]   (release by default; asan runs the same tests sanitized)
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
scripts/build.sh "$preset"  # installs what is missing first (python3 among it)
/usr/bin/python3 scripts/check_modules.py  # the one-way module rule (also the CTest modules_check)
/usr/bin/python3 scripts/check_function_length.py  # no function over 80 lines (function_length_check)
/usr/bin/python3 scripts/check_tests_mirror.py  # a test file per public header (tests_mirror_check)
ctest --preset "$preset" -j "${G2P_JOBS:-$(nproc)}"
