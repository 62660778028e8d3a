#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The container proof (ctest label "container"): on a Docker engine of its own, builds the image with
# scripts/build-image.sh around BUILD_DIR's programs (--prebuilt; with --from-source, label "dockerfile", from
# docker/Dockerfile's own build stage instead), runs mocapd in it (--network host, UDP on loopback), feeds it from mocap-sim on the
# host, reads every segment back with mocap-echo, waits for the HEALTHCHECK to say healthy, and times
# `docker stop`. Where no engine can be started it skips (exit 77), except under CI=true, where it fails.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: tests/deploy/container_test.sh [--from-source] BUILD_DIR

BUILD_DIR holds the host's mocap-sim and mocap-echo, and the programs the image gets (without --from-source). The debootstrap tarball and the engine's layers are kept
in $MOCAP_DEPLOY_CACHE (default BUILD_DIR/deploy-cache) for the next run; the container, the image built
here, the engine and its sockets are removed at the end, also on failure.
MOCAP_TEST_DOMAIN is its DDS domain (ctest sets it from tests/test_domains.cmake).
Exit codes: 0 passed, 1 failed, 77 skipped (no Docker engine can be started here; never under CI=true).
EOF
}
from_source=false
case "${1-}" in
  -h | --help) usage; exit 0 ;;
  --from-source) from_source=true; shift ;;
esac
[ -n "${1-}" ] || { usage >&2; exit 1; }
build=$(cd "$1" && pwd)
root=$(cd "$(dirname "$0")/../.." && pwd)
cache=${MOCAP_DEPLOY_CACHE:-$build/deploy-cache}
domain=${MOCAP_TEST_DOMAIN:?is not set (ctest sets it from tests/test_domains.cmake)}

unavailable() {
  if [ "${CI-}" = true ]; then
    echo "container test: FAIL: $1 (CI=true)" >&2
    exit 1
  fi
  echo "container test: SKIPPED: $1" >&2
  exit 77
}
fail() {
  echo "container test: FAIL: $*" >&2
  exit 1
}
# Polls `$@` every 0.2 s until it succeeds; fails after $timeout_s seconds.
wait_until() {
  local timeout_s=$1 what=$2
  shift 2
  local deadline=$((SECONDS + timeout_s))
  until "$@" >/dev/null 2>&1; do
    [ $SECONDS -lt $deadline ] || fail "$what: not within $timeout_s s"
    sleep 0.2
  done
}
# Seconds since $1, an earlier $EPOCHREALTIME.
elapsed_since() { awk -v now="$EPOCHREALTIME" -v then="$1" 'BEGIN { printf "%.2f", now - then }'; }

[ "$(id -u)" -eq 0 ] || unavailable "needs root to start dockerd"
for tool in dockerd docker debootstrap; do
  command -v "$tool" >/dev/null || unavailable "$tool not installed (scripts/install-deps.sh installs it)"
done

tmp=$(mktemp -d /tmp/mocap-docker.XXXXXX)  # short: containerd's sockets live below it
name=mocapd-test-$$
image=mocapd-test:$$
export DOCKER_HOST=unix://$tmp/docker.sock
sim_pid=
cleanup() {
  set +e
  [ -z "$sim_pid" ] || { kill "$sim_pid"; wait "$sim_pid"; } 2>/dev/null
  if [ -f "$tmp/dockerd.pid" ]; then
    docker rm -f "$name" >/dev/null 2>&1
    docker rmi --no-prune "$image" "$image-runtime" >/dev/null 2>&1  # layers stay cached for the next build
    local pid
    pid=$(cat "$tmp/dockerd.pid")
    kill "$pid" 2>/dev/null
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    kill -9 "$pid" 2>/dev/null
    rm -f "$cache/engine.pid"
  fi
  # dockerd leaves its network namespace's nsfs mounted below the exec root, even after a clean stop.
  awk -v tmp="$tmp/" 'index($2, tmp) == 1 {print $2}' /proc/self/mounts | sort -r | xargs -r -n1 umount -l
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP  # run cleanup on a signal too (ctest's timeout)

# An engine of our own: its own data, exec root and socket; no bridge, no iptables rules, no NAT (every
# container here uses the host's network).
mkdir -p "$cache"
if [ -d "$cache/engine" ] && [ "$(du -sm "$cache/engine" | cut -f1)" -gt 12000 ]; then
  echo "container test: the cached engine data passed 12 GB; starting from nothing"
  rm -rf "$cache/engine"
fi
# An engine of an earlier run that was killed before its cleanup (SIGKILL) still holds the data: end it.
if [ -f "$cache/engine.pid" ] && grep -qzF -- "$cache/engine" "/proc/$(cat "$cache/engine.pid")/cmdline" 2>/dev/null; then
  echo "container test: stopping the engine a killed run left (pid $(cat "$cache/engine.pid"))"
  kill "$(cat "$cache/engine.pid")"
  for _ in $(seq 100); do kill -0 "$(cat "$cache/engine.pid")" 2>/dev/null || break; sleep 0.2; done
fi
dockerd --data-root "$cache/engine" --exec-root "$tmp/exec" -H "$DOCKER_HOST" --pidfile "$tmp/dockerd.pid" \
  --bridge=none --iptables=false --ip-masq=false >"$tmp/dockerd.log" 2>&1 &
dockerd_pid=$!
echo $dockerd_pid >"$cache/engine.pid"
deadline=$((SECONDS + 60))
until docker version >/dev/null 2>&1; do
  kill -0 $dockerd_pid 2>/dev/null || unavailable "dockerd did not start: $(tail -3 "$tmp/dockerd.log")"
  [ $SECONDS -lt $deadline ] || unavailable "dockerd did not answer within 60 s"
  sleep 0.2
done

build_start=$EPOCHREALTIME
# The CAs this host trusts, for npm behind a TLS-intercepting proxy (the build stage only).
extra_ca=${NODE_EXTRA_CA_CERTS:-${SSL_CERT_FILE:-/etc/ssl/certs/ca-certificates.crt}}
[ -r "$extra_ca" ] || extra_ca=none
source_option=(--prebuilt "$build")
! $from_source || source_option=()
"$root/scripts/build-image.sh" --tag "$image" --cache "$cache" --extra-ca "$extra_ca" "${source_option[@]}" ||
  fail "the image did not build"
build_s=$(elapsed_since "$build_start")
size_mb=$(($(docker image inspect -f '{{.Size}}' "$image") / 1000000))

# The host's clients and the container's mocapd share one file: the 17-segment actor over UDP on loopback,
# on the test's own domain.
config=$tmp/mocapd.yaml
sed -e "s/^  domain: 0$/  domain: $domain/" -e 's/^  transport: shm .*/  transport: udp/' \
  "$root/config/full_body.yaml" >"$config"
grep -q "^  domain: $domain$" "$config" && grep -q '^  transport: udp$' "$config" ||
  fail "config/full_body.yaml no longer has the dds lines this test rewrites"
chmod 0644 "$config"

run_start=$EPOCHREALTIME
docker run -d --name "$name" --network host -v "$config:/etc/mocap/mocapd.yaml:ro" "$image" >/dev/null
[ "$(docker inspect -f '{{.Config.User}}' "$name")" = mocap ] || fail "the container does not run as mocap"
[ "$(docker exec "$name" id -u)" != 0 ] || fail "mocapd runs as root in the container"
docker exec "$name" test -w /var/lib/mocapd || fail "the calibration volume is not writable for mocap"
docker exec "$name" test -f /usr/local/share/mocap/web/index.html || fail "mocap-web's page is missing"
docker exec "$name" mocap-web --version >/dev/null || fail "mocap-web does not run in the image"

healthy() { [ "$(docker inspect -f '{{.State.Health.Status}}' "$name")" = healthy ]; }
wait_until 90 "HEALTHCHECK healthy" healthy
healthy_s=$(elapsed_since "$run_start")

"$build/clients/sim/mocap-sim" --config "$config" --timeout 30 >"$tmp/sim.log" 2>&1 &
sim_pid=$!
# Skeleton frames list every segment (after its actor) with its health: each of the 17 must be seen "ok"
# within 150 frames.
"$build/clients/echo/mocap-echo" --config "$config" --topic skeleton --count 150 --timeout 30 \
  >"$tmp/echo.log" 2>&1 || fail "mocap-echo: $(tail -5 "$tmp/echo.log")"
segments=$(awk '/^ *- *\{ *name:/ {sub(/.*name: */, ""); sub(/,.*/, ""); print}' "$config")
[ "$(echo "$segments" | wc -l)" -eq 17 ] || fail "expected 17 segments in the configuration"
for segment in $segments; do
  grep -Eq "^[^ ]+ +$segment .* ok " "$tmp/echo.log" || fail "segment $segment never ok in mocap-echo"
done
kill "$sim_pid"
wait "$sim_pid" || true
sim_pid=

stop_start=$EPOCHREALTIME
docker stop -t 10 "$name" >/dev/null
stop_s=$(elapsed_since "$stop_start")
exit_code=$(docker inspect -f '{{.State.ExitCode}}' "$name")
[ "$exit_code" = 0 ] || fail "mocapd exited $exit_code on docker stop: $(docker logs --tail 5 "$name" 2>&1)"
awk -v s="$stop_s" 'BEGIN { exit !(s < 10) }' || fail "docker stop took $stop_s s: killed after the grace period"
docker logs "$name" 2>&1 | grep -q stopped || fail "mocapd did not log its clean stop"

printf 'container test: image built in %.0f s, %d MB; healthy %.1f s after docker run; 17 segments ok;\n' \
  "$build_s" "$size_mb" "$healthy_s"
printf 'container test: docker stop %.2f s, exit 0\n' "$stop_s"
