<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on the loopback interface only, unicast discovery: for tests on machines whose
     only network is loopback (and so parallel test runs never reach the real network).
     Use with CYCLONEDDS_URI=file://.../cyclonedds_loopback.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
