#!/usr/bin/env bash
# Installs the Debian 12 packages biotrack builds and tests with, once: packages already present
# are skipped, so a second run costs a dpkg query. As root it runs apt-get; otherwise it prints
# the one apt-get line to run and fails.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libnlopt-cxx-dev libceres-dev libsundials-dev libyaml-cpp-dev libcli11-dev
  nlohmann-json3-dev libmuparser-dev libgtest-dev libgmock-dev libbenchmark-dev libboost-dev
  clang-14 libclang-rt-14-dev python3 python3-matplotlib python3-numpy parallel
  python3-dev pybind11-dev python3-pybind11 python3-scipy python3-pytest python3-yaml
  python3-distributed chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} Debian packages present"
  exit 0
fi
line="apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: missing Debian packages; run as root:" >&2
  echo "  apt-get update && $line" >&2
  exit 1
fi
echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends "${missing[@]}"
