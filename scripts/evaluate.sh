#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what is missing, builds, and runs the filters over the BROAD trials (real data, optical ground
# truth), printing the accuracy table. The trials: ../shared/data/broad beside the checkout, or MOCAP_BROAD_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
cmake -S . -B build -G Ninja
cmake --build build --target mocap-eval
broad_dir=${MOCAP_BROAD_DIR:-../shared/data/broad}
exec ./build/clients/eval/mocap-eval "$broad_dir"/*.csv
