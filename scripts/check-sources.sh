#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Source rules that a compiler does not check: clang-format on every tracked C++ file, and filters/ stays
# pure math (Eigen and the standard library only).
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
echo "check-sources: ${#sources[@]} files formatted, filters/ pure"
