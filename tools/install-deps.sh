#!/usr/bin/env bash
# Installs every Debian 12 package that scenecheck's build, tests and tools need.
# Idempotent: when everything is present it only checks (no network, ~1 s).
# Run as root (or with sudo available).
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build ccache pkg-config git
  # libraries
  libeigen3-dev libbullet-dev libosmesa6-dev libopencv-dev libopencv-contrib-dev
  libpcl-dev libassimp-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev zlib1g-dev
  libpng-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # the example Python stack (examples/python_stack) and the report's browser test
  python3 python3-numpy python3-opencv chromium
  # the one-node Slurm of the `slurm` test (tools/cluster/local-slurm.sh)
  slurm-wlm munge
  # fuzzing (the `fuzz` preset: clang with libFuzzer and the sanitizers' runtime)
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${missing[@]}"
echo "install-deps: done"
