#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs the Debian 12 packages mocap needs, only those that are missing. Idempotent, no prompts.
set -euo pipefail

packages=(
  cmake g++ make ninja-build ccache pkg-config git python3 clang-format
  libeigen3-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless cpp
  libyaml-cpp-dev libspdlog-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev chromium
  clang libclang-rt-14-dev cyclonedds-dev cyclonedds-tools
)
# mocap-web gets three.js and its test playwright-core with npm at build time. Use the machine's Node.js
# if it has one (some images bring a newer one than Debian's); otherwise Debian's.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" </dev/null
