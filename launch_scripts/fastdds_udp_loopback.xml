<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profile equivalent to the rdv default transport "udp" (udp_loopback):
  UDPv4 restricted to the 127.0.0.1 interface, builtin transports disabled, discovery by
  unicast on 127.0.0.1 (metatraffic unicast + initial peers, no multicast needed).

  Participant profile name: rdv_udp_loopback

  Use: select transport "xml" with this file and that profile name, i.e.
        rdv::dds::DdsSettings{.transport = Transport::kXmlProfile, .xml_profile_file = <this file>,
         .xml_participant_profile = "rdv_udp_loopback"}
  Edit a copy to change transports. Profile names and transport ids are unique across the
  rdv files: Fast DDS 2.9 silently keeps the first definition of a duplicate name when
  several files are loaded into one process.
  maxInitialPeersRange: participant ids (one port pair each) probed on 127.0.0.1 during
  discovery; keep it above the number of participants per host and domain.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rdv_udp_loopback.udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="rdv_udp_loopback">
      <rtps>
        <name>rdv</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>rdv_udp_loopback.udp</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
