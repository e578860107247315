<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile for AffordDex: shared memory with a 32 MB segment, so depth images and
     point clouds (0.5-2 MB) between processes on one machine go through shared memory instead
     of fragmented UDP (where a lost fragment waits for the next reliability heartbeat).
     UDPv4 stays available for other machines. Used when FASTDDS_DEFAULT_PROFILES_FILE names it. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>afforddex_shm</transport_id>
      <type>SHM</type>
      <segment_size>33554432</segment_size>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>afforddex_udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="afforddex_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>afforddex_shm</transport_id>
        <transport_id>afforddex_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
