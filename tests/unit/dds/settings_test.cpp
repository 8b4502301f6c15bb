// DdsSettings parsing/validation and the QoS helpers (no network).

#include "rdv/dds/settings.hpp"

#include <gtest/gtest.h>

#include "rdv/dds/qos.hpp"

namespace {

using namespace rdv::dds;
namespace fdds = eprosima::fastdds::dds;

TEST(DdsSettings, ParsesTransportNames) {
  EXPECT_EQ(parse_transport("udp"), Transport::kUdpLoopback);
  EXPECT_EQ(parse_transport("udp_loopback"), Transport::kUdpLoopback);
  EXPECT_EQ(parse_transport("udp+shm"), Transport::kUdpLoopbackShm);
  EXPECT_EQ(parse_transport("udp_loopback_shm"), Transport::kUdpLoopbackShm);
  EXPECT_EQ(parse_transport("builtin"), Transport::kBuiltin);
  EXPECT_EQ(parse_transport("xml"), Transport::kXmlProfile);
  for (Transport t : {Transport::kUdpLoopback, Transport::kUdpLoopbackShm, Transport::kBuiltin,
                      Transport::kXmlProfile}) {
    EXPECT_EQ(parse_transport(to_string(t)), t);
  }
}

TEST(DdsSettings, RejectsUnknownTransportWithTheValueInTheMessage) {
  try {
    parse_transport("tcp");
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("\"tcp\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_transport(""), rdv::Error);  // DdsError is an rdv::Error
}

TEST(DdsSettings, DefaultIsUdpLoopbackAndValid) {
  const DdsSettings s;
  EXPECT_EQ(s.transport, Transport::kUdpLoopback);
  EXPECT_NO_THROW(validate(s));
}

TEST(DdsSettings, ValidateRejectsBadValues) {
  DdsSettings s;
  s.domain_id = 233;
  EXPECT_THROW(validate(s), DdsError);
  s = DdsSettings{};
  s.liveliness_lease_s = 0.0;
  EXPECT_THROW(validate(s), DdsError);
  s = DdsSettings{};
  s.transport = Transport::kXmlProfile;
  EXPECT_THROW(validate(s), DdsError);  // no file
  s.xml_profile_file = "x.xml";
  EXPECT_THROW(validate(s), DdsError);  // no profile name
  s.xml_participant_profile = "rdv_udp_loopback";
  EXPECT_NO_THROW(validate(s));
}

TEST(Qos, StateIsReliableVolatileKeepLastWithLease) {
  DdsSettings s;
  s.liveliness_lease_s = 1.5;
  const QosProfile p = qos_state(s, 4, Seconds(0.25));
  EXPECT_EQ(p.writer.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(p.reader.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(p.writer.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(p.writer.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(p.writer.history().depth, 4);
  EXPECT_EQ(p.reader.history().depth, 4);
  EXPECT_EQ(p.writer.liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS);
  EXPECT_DOUBLE_EQ(p.writer.liveliness().lease_duration.to_ns() * 1e-9, 1.5);
  EXPECT_EQ(p.writer.liveliness().lease_duration, p.reader.liveliness().lease_duration);
  EXPECT_LT(p.writer.liveliness().announcement_period, p.writer.liveliness().lease_duration);
  EXPECT_DOUBLE_EQ(p.writer.deadline().period.to_ns() * 1e-9, 0.25);
  EXPECT_EQ(p.writer.deadline().period, p.reader.deadline().period);
  EXPECT_EQ(p.writer.data_sharing().kind(), fdds::OFF);
}

TEST(Qos, LatchedIsTransientLocalOnBothSides) {
  const QosProfile p = qos_latched(DdsSettings{});
  EXPECT_EQ(p.writer.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(p.reader.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(p.writer.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(p.writer.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(p.writer.history().depth, 1);
  EXPECT_EQ(p.writer.resource_limits().max_instances, kMaxInstances);
  EXPECT_GE(p.writer.resource_limits().max_samples,
            kMaxInstances * p.writer.resource_limits().max_samples_per_instance);
}

TEST(Qos, EventKeepsAllByDefault) {
  const QosProfile p = qos_event(DdsSettings{});
  EXPECT_EQ(p.writer.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(p.reader.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(p.writer.resource_limits().max_samples_per_instance, kEventMaxSamplesPerInstance);
  const QosProfile deep = qos_event(DdsSettings{}, 256);
  EXPECT_EQ(deep.writer.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(deep.writer.history().depth, 256);
}

TEST(Qos, ForKindMatchesHelpers) {
  const DdsSettings s;
  EXPECT_EQ(qos_for(QosKind::kLatched, s).writer.durability().kind,
            fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(qos_for(QosKind::kEvent, s).writer.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(qos_for(QosKind::kState, s).writer.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
}

}  // namespace
