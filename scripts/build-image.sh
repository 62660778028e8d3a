#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds mocapd's container image from docker/Dockerfile, or (--prebuilt) around the programs of a host
# build. Where the Docker engine has no debian:bookworm and no registry is reachable, it first makes one with
# debootstrap (the tarball is kept in the cache folder, so the next engine imports it in seconds).
set -euo pipefail

usage() {
  cat <<'EOF'
usage: scripts/build-image.sh [--tag NAME] [--cache DIR] [--extra-ca FILE|none] [--mirror URL]
                             [--prebuilt BUILD_DIR | --base-only]

Builds the image (docker build --network host -f docker/Dockerfile) against the engine DOCKER_HOST names
(as for docker itself). The base image debian:bookworm, when the engine lacks it, is imported from
DIR/debian-bookworm-minbase.tar, made first by `debootstrap --variant=minbase` (root) when missing.
  --prebuilt DIR    no compiling: docker/Dockerfile's runtime stage with the programs of the Debian 12 build
                    tree DIR (cmake --install DIR --strip), as docker/prebuilt.Dockerfile says
  --base-only       only make the debootstrap tarball in the cache folder (no Docker engine needed)
  --tag NAME        image name (default mocapd:latest)
  --cache DIR       where the base tarball is kept (default build/deploy-cache)
  --extra-ca FILE   a PEM CA bundle the build stage trusts, for HTTPS through a TLS-intercepting proxy
                    (default $NODE_EXTRA_CA_CERTS, else $SSL_CERT_FILE, when set); `none`: no extra CA.
                    Only the build stage sees it (docker/extra-ca/README.md)
  --mirror URL      Debian mirror for debootstrap (default: the first of this machine's apt sources)
Exit codes: 0 image built, 1 bad command line, 2 the --extra-ca file is unreadable, 3 debootstrap, the import
or the build failed.
EOF
}

root=$(cd "$(dirname "$0")/.." && pwd)
tag=mocapd:latest
cache=$root/build/deploy-cache
extra_ca=${NODE_EXTRA_CA_CERTS:-${SSL_CERT_FILE:-none}}
mirror=
prebuilt=
base_only=false
while [ $# -gt 0 ]; do
  case "$1" in
    --tag | --cache | --extra-ca | --mirror | --prebuilt)
      [ $# -ge 2 ] || { echo "build-image: $1 needs a value" >&2; exit 1; }
      case "$1" in
        --tag) tag=$2 ;;
        --cache) cache=$2 ;;
        --extra-ca) extra_ca=$2 ;;
        --mirror) mirror=$2 ;;
        --prebuilt) prebuilt=$2 ;;
      esac
      shift 2 ;;
    --base-only) base_only=true; shift ;;
    -h | --help) usage; exit 0 ;;
    *) echo "build-image: unknown argument '$1'" >&2; usage >&2; exit 1 ;;
  esac
done
if [ -n "$prebuilt" ] && [ ! -f "$prebuilt/CMakeCache.txt" ]; then
  echo "build-image: --prebuilt $prebuilt: not a CMake build tree" >&2
  exit 1
fi
if [ "$extra_ca" != none ] && [ ! -r "$extra_ca" ]; then
  echo "build-image: --extra-ca $extra_ca: not a readable file" >&2
  exit 2
fi

# The mirror this machine's apt uses: deb822 sources first, then the one-line format.
apt_mirror() {
  local uri
  uri=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
  [ -n "$uri" ] || uri=$(awk '$1 == "deb" && $2 !~ /^\[/ {print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)
  echo "${uri:-http://deb.debian.org/debian}"
}

# As Debian's own -slim images: no downloaded packages or apt caches, and no manuals, documentation (but
# the copyright files) or translations, neither now nor from later installs. Halves the runtime image.
slim_rootfs() {
  local rootfs=$1
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/cache/apt/*.bin "$rootfs"/var/lib/apt/lists/*
  cat >"$rootfs/etc/apt/apt.conf.d/docker-clean" <<'EOF'
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
EOF
  cat >"$rootfs/etc/dpkg/dpkg.cfg.d/docker-slim" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
EOF
  find "$rootfs/usr/share/doc" -mindepth 2 ! -name copyright ! -type d -delete
  # Files only: update-alternatives (openjdk, for fastddsgen) fails where /usr/share/man/man1 is missing.
  find "$rootfs/usr/share/man" "$rootfs/usr/share/info" "$rootfs/usr/share/locale" ! -type d -delete
}

make_base_tarball() {
  local tarball=$1 rootfs
  mkdir -p "$cache"
  rootfs=$(mktemp -d "$cache/rootfs.XXXXXX")
  echo "build-image: debootstrap --variant=minbase bookworm from ${mirror:-$(apt_mirror)} (a few minutes)"
  if ! debootstrap --variant=minbase bookworm "$rootfs" "${mirror:-$(apt_mirror)}" >"$cache/debootstrap.log" 2>&1; then
    echo "build-image: debootstrap failed, see $cache/debootstrap.log" >&2
    rm -rf "$rootfs"
    return 3
  fi
  slim_rootfs "$rootfs"
  tar -C "$rootfs" -c . >"$tarball.partial"
  mv "$tarball.partial" "$tarball"
  rm -rf "$rootfs"
}

tarball=$cache/debian-bookworm-minbase.tar
if $base_only; then
  [ -f "$tarball" ] || make_base_tarball "$tarball" || exit 3
  echo "build-image: base tarball $tarball"
  exit 0
fi
if ! docker image inspect debian:bookworm >/dev/null 2>&1; then
  [ -f "$tarball" ] || make_base_tarball "$tarball" || exit 3
  echo "build-image: docker import $tarball debian:bookworm"
  docker import "$tarball" debian:bookworm >/dev/null || exit 3
fi

ca_copy=$root/docker/extra-ca/build-image.crt
trap 'rm -f "$ca_copy"' EXIT
[ "$extra_ca" = none ] || cp "$extra_ca" "$ca_copy"

start=$(date +%s)
if [ -n "$prebuilt" ]; then
  stage=$(mktemp -d "${TMPDIR:-/tmp}/mocap-image-stage.XXXXXX")
  trap 'rm -f "$ca_copy"; rm -rf "$stage"' EXIT
  DESTDIR=$stage cmake --install "$prebuilt" --prefix /usr/local --strip >/dev/null || exit 3
  docker build --network host -f "$root/docker/Dockerfile" --target runtime -t "$tag-runtime" "$root" || exit 3
  docker build -f "$root/docker/prebuilt.Dockerfile" --build-arg "RUNTIME=$tag-runtime" -t "$tag" "$stage" ||
    exit 3
else
  describe=$(git -C "$root" describe --always --dirty --tags 2>/dev/null || echo unknown)
  docker build --network host -f "$root/docker/Dockerfile" --build-arg "MOCAP_GIT_DESCRIBE=$describe" \
    -t "$tag" "$root" || exit 3
fi
size=$(docker image inspect -f '{{.Size}}' "$tag")
echo "build-image: $tag built in $(($(date +%s) - start)) s, $((size / 1000000)) MB"
