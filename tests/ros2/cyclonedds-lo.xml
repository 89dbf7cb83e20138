<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for the ROS 2 tests: the loopback interface only, no
     multicast (lo has none), discovery by unicast to the participants' ports
     on 127.0.0.1. Used inside a private network namespace (netns.sh). -->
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
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
