#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The main job: installs what is missing, builds, and shows a body moving. mocap-sim plays a simulated
# actor wearing 17 IMUs (config/full_body.yaml) in real time, mocapd estimates every segment, mocap-echo
# prints the segment angles as a live table and mocap-web shows the skeleton in a browser (it prints the
# URL); mocap-command calibrates the actor while it stands still. All of them talk DDS over shared memory.
# Ctrl-C stops them.
#
#   scripts/run.sh [SECONDS]   SECONDS: stop by itself after this long (default: until Ctrl-C; without a
#                              terminal or with CI=true, 20 s, so that it always ends)
# Environment: MOCAP_BUILD_DIR (default build), MOCAP_DOMAIN (default: the YAML's dds.domain),
# MOCAP_WEB_PORT (default 8080; 0: any free port).
set -euo pipefail
cd "$(dirname "$0")/.."

duration=${1:-}
if [ -n "$duration" ] && ! [[ "$duration" =~ ^[0-9]+([.][0-9]+)?$ ]]; then
  echo "usage: $0 [SECONDS]" >&2
  exit 2
fi
interactive=false
if [ -t 1 ] && [ "${CI:-}" != "true" ]; then interactive=true; fi
if [ -z "$duration" ] && [ "$interactive" = false ]; then duration=20; fi

./scripts/install-deps.sh
build=${MOCAP_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja >/dev/null
cmake --build "$build" --target mocapd mocap-sim mocap-echo mocap-web mocap-command

config=config/full_body.yaml
domain_args=()
[ -z "${MOCAP_DOMAIN:-}" ] || domain_args=(--domain "$MOCAP_DOMAIN")
logs=$(mktemp -d "${TMPDIR:-/tmp}/mocap-run.XXXXXX")

pids=()
cleanup() {
  trap - INT TERM EXIT
  # The sim first, so mocapd drains what it has; echo last but one; then the table printer sees EOF.
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap 'cleanup; exit 130' INT TERM
trap cleanup EXIT

# A calibration of this run's own: the simulated actor's mountings are not the user's.
./"$build"/server/mocapd --config "$config" "${domain_args[@]}" --calibration-file "$logs/calibration.yaml" \
  2>"$logs/mocapd.log" &
mocapd_pid=$!

# The browser viewer; the table runs without it if it cannot start (e.g. the port is taken).
./"$build"/clients/web/mocap-web --config "$config" "${domain_args[@]}" --port "${MOCAP_WEB_PORT:-8080}" \
  >"$logs/web.out" 2>"$logs/web.log" &
web_pid=$!
url=""
for _ in $(seq 100); do
  url=$(sed -n 's/^mocap-web: \(http:[^ ]*\)$/\1/p' "$logs/web.out")
  [ -z "$url" ] && kill -0 "$web_pid" 2>/dev/null || break
  sleep 0.1
done
if [ -n "$url" ]; then
  viewer="viewer: $url (mocap-web; open it in a browser)"
else
  viewer="viewer: mocap-web did not start ($(tail -n 1 "$logs/web.log")); try MOCAP_WEB_PORT=0"
fi
echo "run: $viewer"

# The table: every SkeletonFrame mocap-echo prints is 18 lines; show one frame in 30 (2 per second) on a
# terminal, redrawn in place, or one in 300 (every 5 s) in a log.
mkfifo "$logs/echo.fifo"
every=30
[ "$interactive" = true ] || every=300
awk -v every="$every" -v redraw="$interactive" -v simlog="$logs/sim.log" -v viewer="$viewer" \
  -v callog="$logs/calibrate.log" '
  /^skeleton / {
    n++
    show = (n % every == 1)
    if (show) {
      phase = ""
      while ((getline line < simlog) > 0) if (line ~ / s: /) phase = line
      close(simlog)
      sub(/^.*\] /, "", phase)
      calibration = "waiting for the actor to stand still"
      while ((getline line < callog) > 0) calibration = line
      close(callog)
      if (redraw == "true") printf "\033[H\033[J"
      printf "mocapd live: segment angles and joint angles (j.*) in degrees, ZYX (docs/skeleton.md)\n"
      printf "%s\n", viewer
      printf "actor: %s\n", phase
      printf "calibration: %s\n", calibration
    }
  }
  show { print; fflush() }
' <"$logs/echo.fifo" &
awk_pid=$!
./"$build"/clients/echo/mocap-echo --config "$config" "${domain_args[@]}" --topic skeleton \
  >"$logs/echo.fifo" 2>"$logs/echo.log" &
echo_pid=$!

# The actor stands still for 4 s plus the script's 5 s: mocap-command calibrates it in that pose, and the
# calibration completes when it starts walking (its knees bend).
sim_args=(--config "$config" "${domain_args[@]}" --speed realtime --warmup 4)
[ -z "$duration" ] || sim_args+=(--duration "$duration")
./"$build"/clients/sim/mocap-sim "${sim_args[@]}" 2>"$logs/sim.log" &
sim_pid=$!
(sleep 3 && exec ./"$build"/clients/command/mocap-command --config "$config" "${domain_args[@]}" --timeout 30 \
  calibrate) >"$logs/calibrate.log" 2>&1 &
calibrate_pid=$!
pids=("$sim_pid" "$echo_pid" "$web_pid" "$calibrate_pid" "$mocapd_pid" "$awk_pid")

echo "run: mocapd, mocap-sim, mocap-echo and mocap-web started (logs in $logs)${duration:+, stopping after $duration s}; Ctrl-C stops"
sim_rc=0
wait "$sim_pid" || sim_rc=$?
pids=("$echo_pid" "$web_pid" "$calibrate_pid" "$awk_pid")
cleanup_rc=0
if kill -0 "$mocapd_pid" 2>/dev/null; then
  echo
  echo "run: the sim finished (exit $sim_rc); what mocapd accepted per sensor:"
  ./"$build"/clients/echo/mocap-echo --config "$config" "${domain_args[@]}" --topic status --count 1 \
    --timeout 5 | awk '/^ +[a-z]/ || /accepted=/' || true
  kill -TERM "$mocapd_pid"
  wait "$mocapd_pid" || cleanup_rc=$?
else
  echo "run: mocapd is not running:" >&2
  cat "$logs/mocapd.log" >&2
  cleanup_rc=1
fi
cleanup
[ "$sim_rc" -eq 0 ] || { echo "run: mocap-sim failed:" >&2; cat "$logs/sim.log" >&2; exit 1; }
[ "$cleanup_rc" -eq 0 ] || exit 1
rm -rf "$logs"
