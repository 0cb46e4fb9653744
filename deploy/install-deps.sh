#!/usr/bin/env bash
# Installs the Debian 12 packages stance needs to build, test and run.
# Usage: deploy/install-deps.sh        (as root, or with sudo available)
# Skips apt entirely when every package is already installed.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev
  libfastrtps-dev fastddsgen fastdds-tools
  libsimbody-dev liburdfdom-dev
  libgtest-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev
  coinor-libipopt-dev libdart-external-odelcpsolver-dev
  cyclonedds-dev cyclonedds-tools
  gnuplot-nox iproute2 iptables procps psmisc python3
  clang-14 libfuzzer-14-dev
  libssl-dev openssl tshark
  systemd openssh-client openssh-server
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
