#!/usr/bin/env bash
# Installs the Debian packages the project needs. Idempotent: installs only what is missing.
# Usage: launch_scripts/setup.sh                     what a mission needs (build the programs, run one)
#        launch_scripts/setup.sh --discovery-server  that, and Fast DDS's discovery server (fastdds-tools:
#                                                    fast-discovery-server; run_mission.sh --discovery-server)
#        launch_scripts/setup.sh --tests             that, and what the tests, benchmarks and fuzzing need
# As root it runs apt-get; otherwise it prints the exact sudo command and exits non-zero.
set -euo pipefail

# A mission: the compiler, Fast DDS with its code generator, CLP, the header libraries, OpenSSL
# (DDS-Security credentials), gnuplot and a font (the route map), iproute2 (`ss`: a free domain).
PACKAGES=(
  cmake g++ make pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen
  coinor-libclp-dev
  libeigen3-dev libboost-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev
  gnuplot-nox fonts-dejavu-core
  iproute2
  openssl libssl-dev
)
# The tests: GoogleTest/GoogleMock, Google Benchmark, Cyclone DDS and Python (interop), Chromium
# (the view test), clang with its sanitizer runtimes (libFuzzer), Fast DDS's discovery server
# (the Discovery Server tests and benchmark).
DISCOVERY_SERVER_PACKAGES=(fastdds-tools)
TEST_PACKAGES=(
  libgtest-dev libgmock-dev libbenchmark-dev libboost-filesystem-dev
  cyclonedds-dev cyclonedds-tools python3
  chromium
  clang libclang-rt-14-dev
  "${DISCOVERY_SERVER_PACKAGES[@]}"
)
case "${1:-}" in
  "") ;;
  --tests) PACKAGES+=("${TEST_PACKAGES[@]}") ;;
  --discovery-server) PACKAGES+=("${DISCOVERY_SERVER_PACKAGES[@]}") ;;
  *) echo "setup: unknown argument $1 (usage: setup.sh [--tests | --discovery-server])" >&2; exit 2 ;;
esac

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
