#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates every accuracy figure from the built mocap-eval and prints markdown tables, for a new dated
# page of docs/results/ (the latest: 2026-12-accuracy-broad.md; how to read them: docs/accuracy.md).
#   tools/accuracy_tables.sh > tables.md
# Env: MOCAP_BROAD_DIR (default ../shared/data/broad from the repo root), MOCAP_EVAL (default
# build/clients/eval/mocap-eval). Deterministic; a few minutes on 2 cores. Progress goes to stderr.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
broad="${MOCAP_BROAD_DIR:-$root/../shared/data/broad}"
eval_bin="${MOCAP_EVAL:-$root/build/clients/eval/mocap-eval}"

# Fail early with a hint rather than deep inside the first sweep.
if [[ ! -x "$eval_bin" ]]; then
  echo "accuracy_tables.sh: $eval_bin missing; build it: cmake --build $root/build --target mocap-eval" >&2
  exit 1
fi
if [[ ! -f "$broad/trials.json" ]]; then
  echo "accuracy_tables.sh: no BROAD trials in $broad (set MOCAP_BROAD_DIR)" >&2
  exit 1
fi

# Sweep JSONs and --out estimates are large and disposable.
work="$(mktemp -d "${TMPDIR:-/tmp}/accuracy_tables.XXXXXX")"
trap 'rm -rf "$work"' EXIT

start=$SECONDS
python3 "$root/tools/accuracy_tables.py" --eval "$eval_bin" --broad "$broad" --work "$work"
echo "accuracy_tables.sh: $((SECONDS - start)) s" >&2
