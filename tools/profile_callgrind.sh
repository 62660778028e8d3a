#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Instructions per sample in mocapd, split into the filter (FilterBank::push: ingest checks + filter
# update), the publication glue (estimate, fill_wire, the SegmentBatch copies) and DDS (everything else: take, write, serialisation,
# the transport's threads), from callgrind runs of mocapd and of mocap-relay (DDS only) under the same
# small load from mocap-bench (callgrind is ~50x slower, so the load is small and some samples may be
# lost; the figures are per sample actually processed). BATCH 1: mocap-bench --batch (one ImuBatch per tick
# in, SegmentBatches out; mocap-relay --batch). docs/performance.md.
#   tools/profile_callgrind.sh [BUILD_DIR] [SENSORS] [RATE_HZ] [SECONDS] [DOMAIN] [BATCH]
set -euo pipefail
build=${1:-build-bench}
sensors=${2:-17}
rate=${3:-50}
seconds=${4:-10}
domain=${5:-90}
batch=$([ "${6:-0}" = 1 ] && echo --batch || true)
out=$(mktemp -d /tmp/mocap-callgrind-XXXXXX)
bench="$build/bench/load/mocap-bench"
"$bench" --write-config "$out/bench.yaml" --actors 1 --sensors "$sensors" --domain "$domain" $batch >/dev/null

# run NAME EXE...: EXE under callgrind, driven by mocap-bench; prints the JSON line to $out/NAME.json
run() {
  local name=$1
  shift
  valgrind --tool=callgrind --callgrind-out-file="$out/$name.callgrind" "$@" --config "$out/bench.yaml" \
    --domain "$domain" >"$out/$name.log" 2>&1 &
  local pid=$!
  sleep 3
  local path=$([ "$name" = mocapd ] && echo mocapd || echo relay)
  local dom=$([ "$name" = mocapd ] && echo "--domain $domain" || echo "--baseline-domain $domain --domain $((domain + 1))")
  "$bench" --external --paths "$path" $dom --actors 1 --sensors "$sensors" --rate "$rate" --duration "$seconds" \
    --warmup 2 --timeout 60 --drain 5 $batch | tail -1 >"$out/$name.json"
  kill -INT $pid
  wait $pid || true
}
run mocapd "$build/server/mocapd" --log-level warn
run relay "$build/clients/replay/mocap-relay" $batch
for name in mocapd relay; do
  callgrind_annotate --inclusive=yes --threshold=100 "$out/$name.callgrind" >"$out/$name.annotate" 2>/dev/null || true
done
python3 - "$out" <<'PY'
import json, re, sys
out = sys.argv[1]
def inclusive(name):
    rows = []
    for line in open(f"{out}/{name}.annotate"):
        m = re.match(r"\s*([\d,]+)\s+(?:\([^)]*\)\s+)?(\S.*)", line)
        if m:
            rows.append((int(m.group(1).replace(",", "")), m.group(2)))
    return rows
def total(name):
    for line in open(f"{out}/{name}.annotate"):
        m = re.match(r"\s*([\d,]+)\s+(?:\([^)]*\)\s+)?PROGRAM TOTALS", line)
        if m:
            return int(m.group(1).replace(",", ""))
    return 0
def find(rows, pattern):
    return max((ir for ir, fn in rows if re.search(pattern, fn)), default=0)
d = json.load(open(f"{out}/mocapd.json"))
r = json.load(open(f"{out}/relay.json"))
rows = inclusive("mocapd")
samples = d["runs"][0]["daemon_accepted"] or 1
relay_samples = max(r["runs"][0]["received"], 1)
push = find(rows, r"mocap::server::FilterBank::push\(")
estimate = find(rows, r"mocap::server::FilterBank::estimate\(")
to_wire = find(rows, r"mocap::server::fill_wire\(")
write = find(rows, r"eprosima::fastdds::dds::DataWriter::write\(void\*\)")
take = find(rows, r"eprosima::fastdds::dds::DataReader::take\(")
receive = find(rows, r"eprosima::fastrtps::rtps::ReceiverResource::OnDataReceived\(")
skeleton = find(rows, r"mocap::server::Daemon::publish_skeletons?\(")
batches = find(rows, r"mocap::server::Daemon::publish_segment_batches\(")
status = find(rows, r"mocap::server::Daemon::publish_status\(")
update = find(rows, r"mocap::filters::\w+::update\(mocap::filters::ImuSample const&\)")
startup = find(rows, r"^\S*main\.cpp:main$")
t = total("mocapd")
# Relay: received counts replies of the measured window only; the relay also saw the warm-up, so use
# its own count from the log if present.
relayed = relay_samples
for line in open(f"{out}/relay.log"):
    m = re.search(r"relayed (\d+) samples", line)
    if m:
        relayed = int(m.group(1))
rt = total("relay")
print(f"callgrind, 1 actor x {d['sensors']} sensors x {d['rate_hz']:.0f} Hz, {samples} samples through mocapd, {relayed} through mocap-relay")
print(f"{'':44s} {'Ir/sample':>10s}")
print(f"{'mocapd, whole process (all threads)':44s} {t / samples:10.0f}")
print(f"{'  of it startup (main thread: config, entities)':44s} {startup / samples:10.0f}")
print(f"{'  FilterBank::push (ingest + filter)':44s} {push / samples:10.0f}")
print(f"{'    of it the filter update':44s} {update / samples:10.0f}")
print(f"{'  FilterBank::estimate + fill_wire':44s} {(estimate + to_wire) / samples:10.0f}")
print(f"{'  DataWriter::write (SegmentState)':44s} {write / samples:10.0f}")
print(f"{'  DataReader::take (ImuSample/ImuBatch)':44s} {take / samples:10.0f}")
print(f"{'  SHM receive thread (ReceiverResource)':44s} {receive / samples:10.0f}")
print(f"{'  SkeletonFrame (60 Hz) + ServerStatus (1 Hz)':44s} {(skeleton + status) / samples:10.0f}")
print(f"{'  publish_segment_batches (incl. its write)':44s} {batches / samples:10.0f}")
rest = t - startup - push - estimate - to_wire - write - take - receive - skeleton - status
print(f"{'  rest: WaitSet, event/discovery threads':44s} {rest / samples:10.0f}")
dds = write + take + receive + rest
print(f"split per sample: filter {update / samples:.0f} Ir, daemon {(push - update + estimate + to_wire + skeleton + status) / samples:.0f} Ir, DDS {dds / samples:.0f} Ir ({100 * dds / (t - startup):.0f} % of mocapd after startup)")
print(f"{'mocap-relay, whole process (DDS only)':44s} {rt / relayed:10.0f}")
PY
echo "callgrind files: $out"
