#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Measures the replay -> mocapd -> record chain and its latency beside a raw Fast DDS round trip
# (docs/daemon.md quotes its output). Not a test: the figures depend on the machine and its load.
# Usage: tests/dds/measure_pipeline.sh BUILD_DIR [DOMAIN]   (DOMAIN and DOMAIN+1 are used)
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR [DOMAIN]}
domain=${2:-201}
repo=$(cd "$(dirname "$0")/../.." && pwd)
broad=${MOCAP_BROAD_DIR:-$repo/../shared/data/broad}
trial=$broad/05_undisturbed_slow_rotation_with_breaks_B.csv  # 207 s, 59 212 samples at 285.7 Hz
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; wait; rm -rf "$work"; }
trap cleanup EXIT

mocapd=$build/server/mocapd
replay=$build/clients/replay/mocap-replay
record=$build/clients/record/mocap-record
relay=$build/bench/relay/mocap-relay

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
  sleep 0.5 # mocapd's writer may match the recorder a little after the recorder matched it
  local t0 t1
  t0=$(date +%s.%N)
  "$replay" --config "$config" --domain "$domain" --speed max --sensor broad "$trial" 2>&1 | sed 's/^.*\] //'
  wait "$r"
  t1=$(date +%s.%N)
  echo "end to end: $rows samples recorded in $(echo "$t1 - $t0" | bc) s"
}

echo "== throughput, SHM, reliable keep_all (config/broad_replay.yaml), one 207 s trial with --speed max"
with_daemon "$repo/config/broad_replay.yaml" throughput "$repo/config/broad_replay.yaml"

echo "== throughput, UDPv4 loopback (same file with transport: udp)"
sed 's/^  transport: shm/  transport: udp/' "$repo/config/broad_replay.yaml" >"$work/broad_udp.yaml"
grep -q '^  transport: udp' "$work/broad_udp.yaml"
with_daemon "$work/broad_udp.yaml" throughput "$work/broad_udp.yaml"

# 17 sensors at 100 Hz for 20 s: 2000 rows of the trial each, at 0.35 x its 285.7 Hz. mocap-replay
# sends them first to mocap-relay on DOMAIN+1 (raw Fast DDS round trip), then to mocapd on DOMAIN: same
# tool, QoS, transport and pattern, one after the other.
latency() {
  local config=$1
  "$relay" --config "$config" --domain $((domain + 1)) 2>"$work/relay.log" &
  local r=$!
  pids+=("$r")
  "$replay" --config "$config" --domain "$domain" --speed 0.35 --latency --baseline-domain $((domain + 1)) \
    "${args[@]}" "${files[@]}" 2>&1 | sed 's/^.*\] //' | grep -v ': sensor imu-'
  kill -INT "$r"
  wait "$r"
}
head -n 2001 "$trial" >"$work/head.csv"
args=()
files=()
for i in $(seq -w 1 17); do args+=(--sensor "imu-$i"); files+=("$work/head.csv"); done

echo "== latency, SHM, best effort (config/full_body.yaml), 17 sensors x 100 Hz for 20 s: raw DDS, then mocapd"
with_daemon "$repo/config/full_body.yaml" latency "$repo/config/full_body.yaml"

echo "== latency, UDPv4 loopback (same file with transport: udp), 17 sensors x 100 Hz for 20 s"
sed 's/^  transport: shm/  transport: udp/' "$repo/config/full_body.yaml" >"$work/full_udp.yaml"
grep -q '^  transport: udp' "$work/full_udp.yaml"
with_daemon "$work/full_udp.yaml" latency "$work/full_udp.yaml"
