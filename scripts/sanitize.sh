#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The server, DDS and reliability tests under AddressSanitizer + UndefinedBehaviorSanitizer: configures
# build-asan/ with MOCAP_SANITIZE=address,undefined (every project target, the generated wire types
# included), builds what those labels need (mocap_tests_LABEL, tests/CMakeLists.txt) and runs them there.
# The first report stops the process that made it (halt_on_error, and UBSan does not recover), so the
# test fails; leaks are reported at exit. Suppressions are only for findings inside uninstrumented system
# libraries (tests/reliability/sanitizers/, each justified there). The soaks are left out: under ASan
# their RSS measures the allocator's quarantine, not mocapd. Bounded: every test has its ctest timeout.
# Usage: scripts/sanitize.sh [ctest arguments...], e.g. scripts/sanitize.sh -R FaultTable
set -euo pipefail
cd "$(dirname "$0")/.."

build=build-asan
supp="$PWD/tests/reliability/sanitizers"
cmake -S . -B "$build" -G Ninja -DMOCAP_WERROR=ON -DMOCAP_SANITIZE=address,undefined \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
labels=(server dds reliability)
cmake --build "$build" --target "${labels[@]/#/mocap_tests_}"

export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1:suppressions=$supp/asan.supp"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1:suppressions=$supp/ubsan.supp"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
start=$(date +%s)
status=0
ctest --test-dir "$build" --output-on-failure -j2 -L "$(IFS='|'; echo "${labels[*]}")" -E '^Soak\.' "$@" ||
  status=$?
echo "sanitize.sh: ctest under ASan+UBSan took $(($(date +%s) - start)) s, exit $status"
exit "$status"
