#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Where mocapd's CPU goes under load: perf samples (cpu-clock: this machine kind has no hardware
# counters) of a running mocapd while mocap-bench drives it, grouped into DDS (Fast DDS, Fast CDR, the
# generated types, the kernel, libc), filter (mocap::filters) and daemon (mocap::server, the rest of
# mocapd). BATCH 1: mocap-bench --batch (ImuBatch in, SegmentBatch out). docs/performance.md.
#   tools/profile_perf.sh [BUILD_DIR] [ACTORS] [SENSORS] [RATE_HZ] [SECONDS] [DOMAIN] [DEPTH] [BATCH]
set -euo pipefail
build=${1:-build-bench}
actors=${2:-10}
sensors=${3:-17}
rate=${4:-1000}
seconds=${5:-20}
domain=${6:-90}
depth=${7:-8}  # keep_last depth of mocap/imu and mocap/segment
batch=$([ "${8:-0}" = 1 ] && echo --batch || true)
out=$(mktemp -d /tmp/mocap-profile-XXXXXX)
"$build/bench/load/mocap-bench" --write-config "$out/bench.yaml" --actors "$actors" --sensors "$sensors" \
  --domain "$domain" --depth "$depth" $batch >/dev/null
"$build/server/mocapd" --config "$out/bench.yaml" --log-level warn 2>"$out/mocapd.log" &
daemon=$!
trap 'kill -INT $daemon 2>/dev/null || true' EXIT
sleep 0.5
perf record -e cpu-clock -F 1999 -p "$daemon" -o "$out/perf.data" 2>"$out/perf.log" &
perf_pid=$!
"$build/bench/load/mocap-bench" --external --paths mocapd --domain "$domain" --actors "$actors" \
  --sensors "$sensors" --rate "$rate" --duration "$seconds" --target-pid "$daemon" $batch | tee "$out/bench.txt"
kill -INT $perf_pid
wait $perf_pid || true
kill -INT $daemon
wait $daemon || true
trap - EXIT
perf report -i "$out/perf.data" --stdio --no-children --sort dso,sym 2>/dev/null >"$out/report.txt"
echo "top symbols:"
grep -v "^#" "$out/report.txt" | grep "%" | head -12 | cut -c1-120
python3 - "$out/report.txt" <<'PY'
import re, sys
groups = {"dds": 0.0, "filter": 0.0, "daemon": 0.0}
detail = {}
for line in open(sys.argv[1]):
    m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.*)", line)
    if not m:
        continue
    pct, dso, sym = float(m.group(1)), m.group(2), m.group(3)
    if dso == "mocapd":
        if "mocap::filters" in sym or "Eigen" in sym:
            g = "filter"
        elif "PubSubType" in sym or "eprosima" in sym or re.search(r"mocap::(ImuSample|ImuBatch|SegmentState|SegmentBatch|Skeleton|Server|Sensor|Vector3|Quaternion|Euler)", sym):
            g = "dds"
        else:
            g = "daemon"
    elif "kernel" in dso:
        g = "dds"  # syscalls and futexes of the transport and the WaitSet
    elif dso.startswith("libstdc++") or dso.startswith("libm"):
        g = "daemon"
    else:
        g = "dds"  # libfastrtps, libfastcdr, libc (memcpy, locks), libfoonathan
    groups[g] += pct
    key = (g, dso)
    detail[key] = detail.get(key, 0.0) + pct
total = sum(groups.values())
print(f"perf cpu-clock samples of mocapd, {total:.1f} % attributed")
for g, v in groups.items():
    print(f"  {g:7s} {v:5.1f} %")
print("by group and DSO:")
for (g, dso), v in sorted(detail.items(), key=lambda kv: -kv[1])[:12]:
    print(f"  {g:7s} {dso:28s} {v:5.1f} %")
PY
echo "perf report: $out/report.txt"
