#pragma once

// The DDS side of rdv_uav_agent --vehicle px4 (docs/px4.md): a participant of its own (native
// naming, no DDS-Security: PX4's agent has neither), PX4's topics and QoS (px4_topics.hpp), the
// Px4Link and Px4Clock of the bridge's core (rdv/uav/px4_vehicle.hpp). Listener callbacks only
// copy the sample and post it onto the io_context, where it is converted (conversions.cpp) and
// handed to the vehicle.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "px4_topics.hpp"
#include "rdv/dds/participant.hpp"
#include "rdv/dds/reader.hpp"
#include "rdv/dds/writer.hpp"
#include "rdv/uav/px4_vehicle.hpp"

namespace rdv::uav_node {

/// rdv_uav_agent's --px4-* options.
struct Px4Options {
  px4_dds::Px4Topics topics;         ///< --px4-namespace, --px4-topic-suffix
  long long domain = -1;             ///< --px4-domain (-1: the mission's --domain)
  std::string origin;                ///< --px4-origin "X,Y" (empty: the tour's start)
  double scale = 1.0;                ///< --px4-scale
  double altitude_m = 20.0;          ///< --px4-altitude
  double acceptance_radius_m = 3.0;  ///< --px4-acceptance-radius
  double setpoint_rate_hz = 20.0;    ///< --px4-setpoint-rate
  double stream_timeout_s = 2.0;     ///< --px4-stream-timeout
  double ready_timeout_s = 10.0;     ///< --px4-ready-timeout
  double ack_timeout_s = 0.5;        ///< --px4-ack-timeout
  int command_tries = 5;             ///< --px4-command-tries
  int system_id = 1;                 ///< --px4-system-id
  double battery_capacity_j = 0.0;   ///< --battery-capacity-j (0: the scenario's battery)
};

/// "X,Y" -> the point; throws InputError naming the option.
common::Vec2 parse_origin(const std::string& text);

class Px4Bridge final : public uav::Px4Link, public uav::Px4Clock {
 public:
  /// `dds`: the mission's settings, of which the transport, lease and domain are kept.
  Px4Bridge(boost::asio::io_context& io, dds::DdsSettings dds, const Px4Options& opt, const std::string& name);
  ~Px4Bridge() override;

  /// Samples go to `v` from now on (before: dropped).
  void attach(uav::Px4Vehicle* v) { vehicle_ = v; }
  /// Sim time = (now - origin) x time scale (0 before the origin is set).
  void set_origin(std::chrono::steady_clock::time_point origin, double time_scale) {
    origin_ = origin;
    scale_ = time_scale;
    has_origin_ = true;
  }
  /// The seven DDS topic names, PX4's outputs first.
  const std::vector<std::string>& topic_names() const { return topic_names_; }

  void send_command(const uav::Px4CommandOut& c) override;
  void send_offboard_mode() override;
  void send_setpoint(const uav::Px4Setpoint& s) override;
  double wall_s() const override;
  double sim_s() const override;
  void post(std::function<void()> fn) override;

 private:
  template <class M>
  void deliver(const M& m, const char* topic);

  boost::asio::io_context& io_;
  std::uint8_t system_id_;
  uav::Px4Vehicle* vehicle_ = nullptr;
  std::chrono::steady_clock::time_point origin_{};
  double scale_ = 0.0;
  bool has_origin_ = false;
  std::map<std::string, int> bad_samples_;  ///< per topic: the first bad sample is a warning, the rest debug
  std::vector<std::string> topic_names_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<px4_msgs::msg::dds_::VehicleCommand_>> command_writer_;
  std::unique_ptr<dds::Writer<px4_msgs::msg::dds_::OffboardControlMode_>> mode_writer_;
  std::unique_ptr<dds::Writer<px4_msgs::msg::dds_::TrajectorySetpoint_>> setpoint_writer_;
  std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::VehicleOdometry_>> odometry_reader_;
  std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::BatteryStatus_>> battery_reader_;
  std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::VehicleStatus_>> status_reader_;
  std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::VehicleCommandAck_>> ack_reader_;
};

}  // namespace rdv::uav_node
