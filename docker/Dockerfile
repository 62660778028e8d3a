# SPDX-License-Identifier: MIT
# mocapd on Debian 12 (bookworm): Fast DDS 2.9 with its matching fastddsgen 2.3, as on the dev machines.
# Build from the repository root:  docker build -f docker/Dockerfile -t mocapd .
# Not built in CI: the project's machines have no Docker engine, so this file is unverified.
FROM debian:bookworm AS build
COPY scripts/install-deps.sh /src/scripts/install-deps.sh
RUN /src/scripts/install-deps.sh
COPY . /src
WORKDIR /src
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMOCAP_BUILD_TESTS=OFF -DMOCAP_BUILD_BENCHMARKS=OFF \
 && cmake --build /build \
 && mkdir -p /opt/mocap/bin \
 && cp /build/server/mocapd /build/clients/replay/mocap-replay /build/clients/record/mocap-record \
       /build/clients/echo/mocap-echo /build/clients/eval/mocap-eval /build/clients/command/mocap-command \
       /build/clients/sim/mocap-sim /opt/mocap/bin/

FROM debian:bookworm
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libfastrtps2.9 libyaml-cpp0.7 libspdlog1.10 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/mocap/bin/ /usr/local/bin/
COPY config/ /etc/mocap/
# Containers that do not share /dev/shm need transport: udp in the YAML (shared memory is same-host only).
# Calibrations go to $XDG_STATE_HOME/mocapd: mount a volume there to keep them. mocap-web (its page and
# three.js live in the build tree) is not in this image.
ENV XDG_STATE_HOME=/var/lib
ENTRYPOINT ["mocapd"]
CMD ["--config", "/etc/mocap/full_body.yaml"]
