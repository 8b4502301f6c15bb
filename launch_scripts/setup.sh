#!/usr/bin/env bash
# Installs every Debian package the project needs. Idempotent: installs only what is missing.
# As root it runs apt-get; otherwise it prints the exact sudo command and exits non-zero.
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen
  coinor-libclp-dev
  libeigen3-dev libboost-dev libboost-filesystem-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox
  iproute2
  openssl libssl-dev
  cyclonedds-dev cyclonedds-tools python3
  chromium fonts-dejavu-core
  clang libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} required packages are installed"
  exit 0
fi

echo "setup: missing packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: run as root, or:"
  echo "  sudo apt-get update && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y ${missing[*]}"
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: installed ${missing[*]}"
