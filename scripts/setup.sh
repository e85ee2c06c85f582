#!/usr/bin/env bash
# Installs exactly the Debian packages exo needs that are missing, then configures and builds.
# Idempotent: a second run installs nothing and only rebuilds what changed.
# Usage: scripts/setup.sh [--no-build]   (EXO_BUILD_DIR overrides build/release)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  g++ cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev libfftw3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev   # components/live_server: Boost.Beast/Asio, header-only
  libfastrtps-dev libfastcdr-dev fastddsgen
  python3 python3-numpy python3-matplotlib python3-yaml procps iproute2
  dpkg-dev file   # cpack -G DEB: dpkg-shlibdeps reads the programs' library dependencies
  openssh-client openssh-server   # exo-launch's remote hosts; the multihost test runs its own sshd
  fastdds-tools iptables   # exo-launch's discovery_server (fastdds discovery); the multihost test blocks multicast
  libnetfilter-queue-dev   # exo-packet-delayer (tests/support): the network fault test's delay and loss
  tcpdump   # the security test's capture (tests/integration/security)
  libzstd-dev liblz4-dev   # MCAP chunk compression (components/mcap); without them only uncompressed chunks
  chromium   # the dashboard's browser test (tests/live/dashboard): headless /usr/bin/chromium
)

# Node.js and npm (the dashboard's chart library, the live tests' reference clients from the npm
# registry): Debian's, unless the machine has its own Node.js already (its npm comes with it).
if ! command -v npm > /dev/null; then packages+=(nodejs npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "exo setup: installing missing packages: ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "${missing[@]}"
fi

# The npm packages: the reference clients the live tests run (tests/live/*) and the dashboard's
# chart library (monitor/dashboard), each pinned by its package-lock.json. A failed install leaves
# no node_modules, so its test reports itself skipped rather than failing half-installed.
for folder in tests/live/*/ monitor/dashboard/; do
  folder=${folder%/}
  [ -f "$folder/package-lock.json" ] || continue
  # Installed, and not older than its lock file (npm ci writes node_modules/.package-lock.json).
  [ "$folder/node_modules/.package-lock.json" -nt "$folder/package-lock.json" ] && continue
  if ! command -v npm > /dev/null; then
    echo "exo setup: npm is not installed: the tests of $folder will be skipped"
    continue
  fi
  echo "exo setup: npm ci --prefix $folder"
  npm ci --prefix "$folder" --no-audit --no-fund ||
    { echo "exo setup: npm ci failed in $folder: its tests will be skipped"; rm -rf "$folder/node_modules"; }
done

if [ "${1:-}" = "--no-build" ]; then exit 0; fi

build_dir="${EXO_BUILD_DIR:-build/release}"
if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build_dir" --parallel "$(nproc)"
