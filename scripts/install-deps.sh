#!/usr/bin/env bash
# Installs the Debian packages kpmp needs, only those that are missing. Idempotent; run as root.
set -euo pipefail
packages=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev libyaml-cpp-dev liburdfdom-dev liburdfdom-headers-dev
  libompl-dev libboost-serialization1.74-dev libode-dev libbullet-dev
  swi-prolog-nox nlohmann-json3-dev libcli11-dev catch2 libbenchmark-dev
  libsqlite3-dev sqlite3 python3 python3-matplotlib libccd-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "kpmp: all ${#packages[@]} Debian packages present"
  exit 0
fi
echo "kpmp: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "kpmp: installing packages needs root (run with sudo)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
