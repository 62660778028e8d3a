# SPDX-License-Identifier: MIT
# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: the one clang build both use, so that the test command
# compiles the tree under the sanitizers once. build-sanitize/ holds every project target (tests included,
# the timing benchmarks not) with AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer's coverage
# (MOCAP_FUZZ), and the libFuzzer targets of tests/fuzz. -O1: the suite's speed matters more than the
# fuzzers' executions per second. No debug information: it cost a quarter of the compile time (16.3 s
# against 12.3 s of CPU for tests/dds/pipeline_test.cpp); ASan's reports still name each frame's function
# (symbol tables) and UBSan's keep their file and line, which they carry without it. Warnings are the g++ build's to fail on (-Werror there): clang 14's
# -Wdouble-promotion also flags uses of the float NAN macro and Fast DDS's long double Duration_t.
sanitized_build=build-sanitize

configure_sanitized_build() {
  if ! command -v clang++ >/dev/null 2>&1; then
    echo "$(basename "$0"): needs clang and its sanitizer and libFuzzer runtime" \
      "(apt-get install clang libclang-rt-14-dev)" >&2
    exit 1
  fi
  cmake -S . -B "$sanitized_build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DMOCAP_WERROR=OFF -DMOCAP_SANITIZE=address,undefined -DMOCAP_FUZZ=ON -DMOCAP_BUILD_BENCHMARKS=OFF \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
    -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" >/dev/null
}
