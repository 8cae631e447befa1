#!/usr/bin/env bash
# Sets ironfit up on Debian 12 and shows it working: installs the build dependencies (Debian
# packages only), builds into build/, and runs `ironfit fit` on a bundled real recording.
#   ./setup.sh             everything, ending with the demo report
#   ./setup.sh --no-demo   install and build only
set -euo pipefail
cd "$(dirname "$0")"

packages=(cmake ninja-build g++ libceres-dev libeigen3-dev libgflags-dev libgoogle-glog-dev
          nlohmann-json3-dev libgtest-dev libbenchmark-dev gcc libxml2-utils
          libcpp-httplib-dev libsqlite3-dev libpq-dev zlib1g-dev libdeflate-dev pkg-config libfmt-dev libgeographiclib-dev
          pybind11-dev python3-dev python3-numpy dpkg-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Laid out for /usr, as the Debian package installs it (`cpack -G DEB` in build/,
# packaging/README.md); `cmake --install build --prefix DIR` installs elsewhere.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr
cmake --build build

if [ "${1:-}" != "--no-demo" ]; then
  echo
  echo "\$ build/ironfit fit --sensor=ak8963 datasets/wwr-magcal/samples.csv"
  build/ironfit fit --sensor=ak8963 datasets/wwr-magcal/samples.csv
fi
