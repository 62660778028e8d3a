#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what is missing, builds, and runs the main job: the filters over the BROAD trials, printing
# the accuracy table.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
cmake -S . -B build -G Ninja
cmake --build build --target mocap-eval
broad_dir=${MOCAP_BROAD_DIR:-../shared/data/broad}
exec ./build/clients/eval/mocap-eval "$broad_dir"/*.csv
