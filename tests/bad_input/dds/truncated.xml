<?xml version="1.0" encoding="UTF-8"?>
<!-- FES Cycle device bus, default profile: this machine only. UDPv4 on 127.0.0.1, no
     multicast, discovery by unicast to the well-known ports on 127.0.0.1 (initial peers),
     the builtin transports (UDPv4 on every interface and shared memory) disabled, so
     nothing listens beyond loopback and nothing is left in /dev/shm. Every FES Cycle DDS
     program uses the participant profile "fescycle_participant" of its profile file. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fescycle_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="fescycle_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fescycle_udp_loopback</transport_id>
        </userTranspo