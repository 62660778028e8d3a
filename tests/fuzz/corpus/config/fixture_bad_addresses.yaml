# SPDX-License-Identifier: MIT
# Broken on purpose: not IPv4 addresses, and a GUID prefix of the wrong shape.
dds:
  transport: udp
  udp:
    interfaces: [127.0.0.1, localhost]
  discovery_server: { address: 10.0.0.300, guid_prefix: "44.53.00" }
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
