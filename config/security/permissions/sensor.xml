<!-- SPDX-License-Identifier: MIT
     Role sensor (IMUs, sensor hubs, mocap-sim, mocap-replay): publishes raw samples and reads nothing. -->
<allow_rule>
  <domains><id_range><min>0</min><max>232</max></id_range></domains>
  <publish>
    <topics>
      <topic>mocap/imu</topic>
      <topic>mocap/imu_batch</topic>
    </topics>
  </publish>
</allow_rule>
