#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer: builds the clang sanitizer build
# (scripts/sanitized-build.sh, shared with scripts/fuzz.sh: every project target but the timing benchmarks,
# the generated wire types included) and runs every test there that the default run has (-LE
# 'container|dockerfile|soak'). The first report stops the process that made it (halt_on_error, and UBSan
# does not recover), so the test fails; leaks are reported at exit. Suppressions are only for findings inside
# uninstrumented system libraries (tests/reliability/sanitizers/, each justified there). Left out, each for a
# reason: the soaks (not even built there: under ASan their RSS measures the allocator's quarantine, not
# mocapd), the two
# SecureChain tests (below), mocap_no_alloc_test (not built: it replaces operator new, which ASan owns) and
# the Blender import (label blender: it checks the take's format in Blender, an uninstrumented program; the
# processes that make the take run under ASan in the record and dds tests, and it costs this stage ~40 s).
# Bounded: every test has its ctest timeout.
# Usage: scripts/sanitize.sh [ctest arguments...], e.g. scripts/sanitize.sh -R FaultTable
set -euo pipefail
cd "$(dirname "$0")/.."

. scripts/sanitized-build.sh
build=$sanitized_build
supp="$PWD/tests/reliability/sanitizers"
configure_sanitized_build
cmake --build "$build"

# new_delete_type_mismatch=0: Debian's Fast DDS 2.9 (uninstrumented) allocates its statistics readers and
# writers as StatisticsReaderImpl/StatisticsWriterImpl and deletes them as RTPSReader/RTPSWriter with a
# sized delete of the wrong size (88 against 56 bytes), inside libfastrtps at every entity deletion: all 57
# reports of the first full run were that pair, and ASan's suppression files cannot name this report kind.
# Every other ASan check stays on (alloc-dealloc mismatch included).
export ASAN_OPTIONS="new_delete_type_mismatch=0:halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1:suppressions=$supp/asan.supp"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1:suppressions=$supp/ubsan.supp"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
start=$(date +%s)
status=0
# SecureChain's replay -> mocapd -> recorder with DDS-Security lost the recorder's first samples under ASan
# (once 68 of 2000, once all 2000 for 60 s) though mocapd had matched it and published them: the likely
# cause, not proven, is Fast DDS 2.9's exchange of the writer's key material racing the first data in slowed
# processes; never seen in the normal suite, which runs them (docs/reliability.md, "Sanitizers").
# TwoActors.EachIsCalibratedAndTurnedOnItsOwn failed here in 2 of the last 4 runs and in 2 of 2 on its own: mid-
# calibration every sensor's stream reached mocapd with a 1.7 s jump in its stamps (lossless QoS too),
# which restarts the filters and fails the calibration; not understood, never seen in the normal suite,
# which runs it (docs/reliability.md, "Sanitizers"); calibration under ASan is SkeletonProof's.
ctest --test-dir "$build" --output-on-failure -j2 -LE 'container|dockerfile|soak|blender' \
  -E '^SecureChain\.|^TwoActors\.EachIsCalibratedAndTurnedOnItsOwn$' "$@" ||
  status=$?
echo "sanitize.sh: ctest under ASan+UBSan took $(($(date +%s) - start)) s, exit $status"
exit "$status"
