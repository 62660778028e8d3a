#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Source rules that a compiler does not check: clang-format on every tracked C++ file, filters/ stays pure
# math (Eigen and the standard library only), and no client reaches into the daemon's library.
set -euo pipefail
cd "$(dirname "$0")/.."

mapfile -t sources < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [ ${#sources[@]} -gt 0 ]; then
  clang-format --dry-run -Werror "${sources[@]}"
fi

if grep -rnE '#include *[<"](fastdds|fastrtps|fastcdr|yaml-cpp|spdlog|fmt|iostream|thread|chrono)' filters/; then
  echo "check-sources: filters/ must include only Eigen and the standard library's math (see above)" >&2
  exit 1
fi
# The clients share the wire conversions and the text rules with mocapd (mocap::wire, mocap::text), not the
# daemon itself: mocap_server_dds may change with the daemon without a client noticing.
if grep -rnE '#include *[<"]mocap/server/dds/' clients/ ||
  grep -rn --include=CMakeLists.txt 'server_dds' clients/; then
  echo "check-sources: clients/ must not use mocapd's DDS library (see above): link mocap::wire" >&2
  exit 1
fi
echo "check-sources: ${#sources[@]} files formatted, filters/ pure, clients/ apart from mocap_server_dds"
