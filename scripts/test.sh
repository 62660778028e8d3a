#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what is missing, builds everything with warnings as errors, checks the source rules and runs
# every test, then each libFuzzer target for 20 s, the suite again under ASan + UBSan (its own build, about
# 20 minutes on 2 cores from nothing, and 7 of tests) and the container proof last, on its own. This is the
# README's test command and what CI runs. Not part of it: the 10-minute soak (label "soak").
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
cmake -S . -B build -G Ninja -DMOCAP_WERROR=ON
cmake --build build
./scripts/check-sources.sh
ctest --test-dir build --output-on-failure -j2 -LE 'container|soak'
./scripts/fuzz.sh 20
./scripts/sanitize.sh
# The container proof builds an image (minutes, both cores): alone, after the others.
ctest --test-dir build --output-on-failure -L container
