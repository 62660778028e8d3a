#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Measures the replay -> mocapd -> record chain (docs/daemon.md quotes its output). Not a test: the
# figures depend on the machine and its load. Usage: tests/dds/measure_pipeline.sh BUILD_DIR [DOMAIN]
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR [DOMAIN]}
domain=${2:-201}
repo=$(cd "$(dirname "$0")/../.." && pwd)
broad=${MOCAP_BROAD_DIR:-$repo/../shared/data/broad}
trial=$broad/02_undisturbed_slow_rotation_B.csv
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; wait; rm -rf "$work"; }
trap cleanup EXIT

mocapd=$build/server/mocapd
replay=$build/clients/replay/mocap-replay
record=$build/clients/record/mocap-record

# Runs mocapd with CONFIG, then "$@" as the client; prints mocapd's CPU time and peak memory.
with_daemon() {
  local config=$1; shift
  "$mocapd" --config "$config" --domain "$domain" --log-level warn 2>"$work/mocapd.log" &
  local d=$!
  pids+=("$d")
  "$@"
  local tick stat
  tick=$(getconf CLK_TCK)
  read -r -a stat <"/proc/$d/stat"
  echo "mocapd cpu: user $(echo "scale=2; ${stat[13]} / $tick" | bc) s, sys $(echo "scale=2; ${stat[14]} / $tick" | bc) s," \
    "peak rss $(awk '/VmHWM/ {print $2, $3}' "/proc/$d/status")"
  kill -INT "$d"
  wait "$d"
}

throughput() {
  local config=$1 rows
  rows=$(($(wc -l <"$trial") - 1))
  rm -f "$work/ready"
  "$record" --config "$config" --domain "$domain" --segment imu --out "$work/rec.csv" --count "$rows" \
    --timeout 120 --ready-file "$work/ready" 2>"$work/record.log" &
  local r=$!
  while [ ! -f "$work/ready" ]; do sleep 0.05; done
  local t0 t1
  t0=$(date +%s.%N)
  "$replay" --config "$config" --domain "$domain" --rate max --sensor broad "$trial" 2>&1 | sed 's/^.*\] //'
  wait "$r"
  t1=$(date +%s.%N)
  echo "end to end: $rows samples recorded in $(echo "$t1 - $t0" | bc) s"
}

echo "== throughput, SHM, reliable keep_all (config/broad_replay.yaml), one trial as fast as possible"
with_daemon "$repo/config/broad_replay.yaml" throughput "$repo/config/broad_replay.yaml"

echo "== throughput, UDPv4 loopback (same file with transport: udp)"
sed 's/^  transport: shm/  transport: udp/' "$repo/config/broad_replay.yaml" >"$work/broad_udp.yaml"
with_daemon "$work/broad_udp.yaml" throughput "$work/broad_udp.yaml"

echo "== latency, SHM, reliable keep_all, one sensor at the recorded pace (285.7 Hz, 20 s)"
head -n 5715 "$trial" >"$work/head.csv"
with_daemon "$repo/config/broad_replay.yaml" \
  "$replay" --config "$repo/config/broad_replay.yaml" --domain "$domain" --latency --sensor broad "$work/head.csv"

echo "== latency and load, SHM, best effort (config/full_body.yaml), 17 sensors at the recorded pace (4857 samples/s, 20 s)"
args=()
files=()
for i in $(seq -w 1 17); do args+=(--sensor "imu-$i"); files+=("$work/head.csv"); done
with_daemon "$repo/config/full_body.yaml" \
  "$replay" --config "$repo/config/full_body.yaml" --domain "$domain" --latency "${args[@]}" "${files[@]}"
