#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets of tests/fuzz in the sanitizer build (scripts/sanitized-build.sh, shared with
# scripts/sanitize.sh) and runs each for SECONDS (default 30) from its committed seeds (tests/fuzz/README.md).
# Fails at the first crash, sanitizer report, leak, slow input (10 s) or memory blow-up (2 GiB); the input
# that did it is in build-sanitize/fuzz-artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/sanitized-build.sh

seconds="${1:-30}"
build=$sanitized_build
configure_sanitized_build
cmake --build "$build" --target mocap_fuzzers

while read -r name executable seeds dict; do
  [ -n "$name" ] || continue
  # New inputs go to build-sanitize/fuzz-corpus/NAME (kept between runs); the committed seeds stay as they are.
  corpus="$build/fuzz-corpus/$name"
  artifacts="$build/fuzz-artifacts/$name/"
  mkdir -p "$corpus" "$artifacts"
  options=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1
    -artifact_prefix="$artifacts")
  [ "$dict" = "-" ] || options+=(-dict="$dict")
  echo "fuzz.sh: $name for ${seconds} s"
  if ! "$executable" "${options[@]}" "$corpus" "$seeds"; then
    echo "fuzz.sh: $name failed; the input is in $artifacts (add it to $seeds and as a unit test)" >&2
    exit 1
  fi
done <"$build/tests/fuzz/fuzzers.txt"
echo "fuzz.sh: every fuzzer ran ${seconds} s without a failure"
