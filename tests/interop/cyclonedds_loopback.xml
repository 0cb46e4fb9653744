<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration for the interop test (and for observing a stance
  set that runs on one host over UDP): loopback only, no multicast.

  The loopback interface usually has no MULTICAST flag, so discovery is by
  unicast: SPDP goes to 127.0.0.1 on the well-known discovery ports of
  participant indices 0..MaxAutoParticipantIndex (7400 + 250 * domain + 10 +
  2 * index, the same formula Fast DDS uses), and this participant takes the
  lowest free index itself, so Fast DDS's initial peers (indices 0..3 by
  default) reach it too.

  Use: CYCLONEDDS_URI=file:///path/to/cyclonedds_loopback.xml
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>9</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
