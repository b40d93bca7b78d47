#!/usr/bin/env bash
# Installs evade's build and test dependencies from Debian 12 packages (as root).
# Quick when everything is present: only missing packages are fetched.
set -euo pipefail

PACKAGES=(
  build-essential cmake g++ clang clang-format
  libeigen3-dev libceres-dev libmujoco-dev libqhull-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libssl-dev
  python3 python3-matplotlib python3-numpy python3-optuna python3-dev pybind11-dev python3-pytest python3-torch
  postgresql python3-psycopg2 slurmctld slurmd munge libdnnl-dev
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
