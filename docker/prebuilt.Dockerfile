# SPDX-License-Identifier: MIT
# The runtime image around programs this machine has already built, for the test command's container proof:
# scripts/build-image.sh --prebuilt BUILD_DIR installs BUILD_DIR into a staging folder (the build context
# here) and builds on docker/Dockerfile's `runtime` stage, so nothing is compiled twice. Users build from
# source with docker/Dockerfile.
ARG RUNTIME=mocapd-runtime:latest
FROM ${RUNTIME}
COPY usr/local/ /usr/local/
# Every library the programs link is in the runtime stage: fail the build here rather than at run time.
RUN if ldd /usr/local/bin/* | grep 'not found'; then exit 1; fi
