#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The README's test command and what CI runs: installs what is missing, builds everything with warnings as
# errors, checks the source rules, runs every test, builds the tree once more with clang under ASan + UBSan
# (with libFuzzer's coverage), runs each libFuzzer target for 20 s and the suite again in that build, and
# last the container proof (the runtime image around this build's programs). Prints each stage's seconds at
# the end. Not part of it: the 10-minute soak (label "soak") and the image built from source (label
# "dockerfile"), both `ctest -L LABEL`.
#
# Two stages overlap where one of them hardly uses the processors: the container's debootstrap base runs
# beside the first build (it waits on the network and the disk), and the sanitizer build runs at nice 19
# beside the default suite, whose tests mostly wait on real-time processes and take the processors first.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/sanitized-build.sh

stage_names=()
stage_seconds=()
run_start=$SECONDS

print_stages() {
  echo
  printf '%-36s %8s\n' "test.sh stage" seconds
  local i
  for i in "${!stage_names[@]}"; do
    printf '%-36s %8d\n' "${stage_names[$i]}" "${stage_seconds[$i]}"
  done
  printf '%-36s %8d\n' "total (wall)" $((SECONDS - run_start))
}

# stage NAME COMMAND...: runs COMMAND, records its seconds; on failure prints the table and exits with it.
stage() {
  local name=$1 start=$SECONDS status=0
  shift
  echo "== test.sh: $name"
  "$@" || status=$?
  stage_names+=("$name")
  stage_seconds+=($((SECONDS - start)))
  if [ "$status" -ne 0 ]; then
    print_stages
    echo "test.sh: stage '$name' failed with exit $status" >&2
    exit "$status"
  fi
}

# background_start LOG COMMAND...: a stage that runs beside the next ones; background_wait NAME LOG ends it.
background_start() {
  local log=$1
  shift
  setsid "$@" >"$log" 2>&1 &
  background_pid=$!
  background_since=$SECONDS
}
# A failed stage ends the run: the background stage's whole process group goes with it.
trap '[ -z "${background_pid-}" ] || kill -- "-$background_pid" "$background_pid" 2>/dev/null || true' EXIT
background_wait() {
  local name=$1 log=$2 status=0
  wait "$background_pid" || status=$?
  background_pid=
  stage_names+=("$name (beside)")
  stage_seconds+=($((SECONDS - background_since)))
  if [ "$status" -ne 0 ]; then
    tail -40 "$log" >&2
    echo "test.sh: stage '$name' failed with exit $status (log: $log)" >&2
  fi
  return "$status"
}

stage "install" ./scripts/install-deps.sh
mkdir -p build
background_start build/container-base.log ./scripts/build-image.sh --base-only --cache build/deploy-cache
# -O2 as the default build type has, without its debug information: a quarter of the compile time, and no
# test reads it (the sanitizer build keeps line tables for its reports).
stage "build (g++, -Werror)" bash -c 'cmake -S . -B build -G Ninja -DMOCAP_WERROR=ON -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" >/dev/null && cmake --build build'
# Not fatal here: without root or debootstrap the container proof itself says why (and fails under CI=true).
background_wait "container base image" build/container-base.log || true
stage "check-sources" ./scripts/check-sources.sh

configure_sanitized_build
background_start build/sanitize-build.log nice -n 19 cmake --build "$sanitized_build"
stage "ctest" ctest --test-dir build --output-on-failure -j2 -LE 'container|dockerfile|soak'
background_wait "build (clang, sanitizers)" build/sanitize-build.log || { print_stages; exit 1; }

stage "fuzz (20 s each)" ./scripts/fuzz.sh 20
stage "ctest (ASan + UBSan)" ./scripts/sanitize.sh
# The container proof starts its own Docker engine and uses both cores for a while: alone, after the others.
stage "container" ctest --test-dir build --output-on-failure -L '^container$'
print_stages
