#!/usr/bin/env bash
# Installs every Debian 12 package rfgrasp needs to build, test and run.
# Non-interactive and idempotent: when everything is present it only checks and exits.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config ccache git curl
  libeigen3-dev libopencv-dev libpcl-dev liboctomap-dev libdynamicedt3d-dev
  coinor-libipopt-dev libfastrtps-dev libfastcdr-dev fastddsgen
  liburdfdom-dev liburdfdom-headers-dev
  libbullet-dev libembree-dev libtorch-dev
  libboost-dev libboost-system-dev libssl-dev libmodbus-dev
  nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev
  libsqlite3-dev libsystemd-dev prometheus-cpp-dev python3-jsonschema python3-yaml
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-19 libclang-rt-19-dev clang-format
  chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
