#!/usr/bin/env bash
# Installs the Debian 12 packages gesture2path needs, only those that are missing.
# Idempotent: when everything is present it only runs dpkg-query (well under a second).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libboost-math-dev libcairo2-dev libhdf5-dev
  libmujoco-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
  libtorch-dev libgloo-dev
  coinor-libipopt-dev
  libzstd-dev zlib1g-dev
  chromium
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev
  python3-h5py python3-scipy python3-statsmodels python3-pandas python3-numpy
  pybind11-dev python3-dev python3-torch python3-pytest
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

# Node.js and npm for the web tests (the MCAP reader and the browser driver); a machine that has
# them from elsewhere (NodeSource) keeps its own
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  echo "install-deps: done"
fi

# the web tests' npm packages (@mcap/core, fzstd, playwright-core) in web/node_modules, exactly
# as web/package-lock.json locks them; reinstalled only when the lock file changes
web="$(cd "$(dirname "$0")/.." && pwd)/web"
stamp="$web/node_modules/.g2p-installed-lock"
if ! cmp -s "$web/package-lock.json" "$stamp" 2>/dev/null; then
  echo "install-deps: npm ci in $web"
  npm ci --prefix "$web" --no-audit --no-fund --loglevel=error
  cp "$web/package-lock.json" "$stamp"
fi
