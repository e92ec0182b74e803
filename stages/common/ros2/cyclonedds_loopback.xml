<?xml version="1.0" encoding="UTF-8"?>
<!-- CycloneDDS on the loopback interface only: no multicast, discovery by unicast to 127.0.0.1, so no packet
     leaves the machine. Used by `miracle validate-go1 --bridge dds` and the tests (stages/common/ros2/dds.py). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
