<?xml version="1.0" encoding="UTF-8"?>
<!-- FES Cycle device bus, opt-in LAN profile (fescycle ... dds-profile resources/dds/lan.xml):
     UDPv4 on every interface with the standard RTPS discovery (multicast 239.255.0.1, the
     well-known ports of the domain), so a bike, a stimulator bridge or a ROS 2 tool on
     another machine of the rig's network is found. Shared memory stays off (no /dev/shm
     segments left by a killed process). Use it on the rig's own network only: the bus is
     not authenticated. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fescycle_udp_lan</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="fescycle_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fescycle_udp_lan</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
