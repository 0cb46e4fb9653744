<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS participant profile "udp_loopback" for the Cyclone DDS interop test:
  UDPv4 only (Cyclone cannot use Fast DDS's shared memory), bound to 127.0.0.1,
  unicast discovery (loopback usually has no multicast).

  - the transport is whitelisted to 127.0.0.1, so nothing leaves the machine;
  - metatraffic and user unicast locators are 127.0.0.1 (port 0: Fast DDS
    fills in the well-known ports of the domain and participant id); with an
    explicit unicast list Fast DDS adds no multicast discovery locator;
  - initial peers 127.0.0.1: SPDP goes to participant ids 0..3 of the domain
    on loopback, where a Cyclone participant with ParticipantIndex auto listens
    (tests/interop/cyclonedds_loopback.xml).

  Only the participant profile is here: the publisher loads the topic QoS
  profiles (robot_state_writer, ...) from deploy/qos/stance_profiles.xml, so
  the test exercises the QoS the stance nodes really use.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>interop_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="udp_loopback">
      <rtps>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <userTransports><transport_id>interop_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
