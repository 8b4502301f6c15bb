#include "px4_bridge.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <cstdlib>
#include <type_traits>
#include <utility>

#include "conversions.hpp"
#include "rdv/common/cli_checks.hpp"
#include "rdv/common/error.hpp"
#include "rdv/dds/node_support.hpp"

namespace rdv::uav_node {

namespace asio = boost::asio;
namespace px4m = px4_msgs::msg::dds_;

common::Vec2 parse_origin(const std::string& text) {
  const auto comma = text.find(',');
  std::string why;
  double x = 0.0, y = 0.0;
  if (comma == std::string::npos || !common::parse_finite(text.substr(0, comma), x, why) ||
      !common::parse_finite(text.substr(comma + 1), y, why))
    throw InputError("--px4-origin: expected X,Y in scenario metres (two finite numbers), got \"" + text + "\"");
  return {x, y};
}

namespace {
std::uint64_t unix_us() { return static_cast<std::uint64_t>(dds::unix_now_ns() / 1000); }
}  // namespace

Px4Bridge::Px4Bridge(asio::io_context& io, dds::DdsSettings dds, const Px4Options& opt, const std::string& name)
    : io_(io), system_id_(static_cast<std::uint8_t>(opt.system_id)) {
  if (opt.domain >= 0) dds.domain_id = static_cast<std::uint32_t>(opt.domain);
  dds.participant_name = name;
  dds.naming =
      dds::Naming::kNative;  // PX4's agent names its topics rt/... and its types px4_msgs::msg::dds_::X_ itself
  dds.security_dir.clear();  // nor does it speak DDS-Security
  dds.security_identity.clear();
  participant_ = std::make_unique<dds::Participant>(dds);
  const auto& t = opt.topics;
  using px4_dds::px4_topic_name;
  auto out_reader = [&](auto& reader, auto tag, const char* topic) {
    using M = typename decltype(tag)::type;
    dds::ReaderOptions o;
    o.topic_name = px4_topic_name<M>(t);
    o.qos = px4_dds::px4_out_qos();
    reader = std::make_unique<dds::Reader<M>>(
        *participant_, [this, topic](const M& m) { asio::post(io_, [this, m, topic] { deliver(m, topic); }); }, o);
  };
  out_reader(odometry_reader_, std::type_identity<px4m::VehicleOdometry_>{}, "vehicle_odometry");
  out_reader(battery_reader_, std::type_identity<px4m::BatteryStatus_>{}, "battery_status");
  out_reader(status_reader_, std::type_identity<px4m::VehicleStatus_>{}, "vehicle_status");
  out_reader(ack_reader_, std::type_identity<px4m::VehicleCommandAck_>{}, "vehicle_command_ack");
  topic_names_ = {odometry_reader_->topic_name(), battery_reader_->topic_name(), status_reader_->topic_name(),
                  ack_reader_->topic_name()};
  auto in_writer = [&](auto& writer, auto tag) {
    using M = typename decltype(tag)::type;
    dds::WriterOptions o;
    o.topic_name = px4_topic_name<M>(t);
    o.qos = px4_dds::px4_in_qos();
    writer = std::make_unique<dds::Writer<M>>(*participant_, o);
  };
  in_writer(command_writer_, std::type_identity<px4m::VehicleCommand_>{});
  in_writer(mode_writer_, std::type_identity<px4m::OffboardControlMode_>{});
  in_writer(setpoint_writer_, std::type_identity<px4m::TrajectorySetpoint_>{});
  for (const std::string& n :
       {command_writer_->topic_name(), mode_writer_->topic_name(), setpoint_writer_->topic_name()})
    topic_names_.push_back(n);
}

Px4Bridge::~Px4Bridge() {
  // Endpoints before their participant.
  command_writer_.reset();
  mode_writer_.reset();
  setpoint_writer_.reset();
  odometry_reader_.reset();
  battery_reader_.reset();
  status_reader_.reset();
  ack_reader_.reset();
  participant_.reset();
}

template <class M>
void Px4Bridge::deliver(const M& m, const char* topic) {
  if (!vehicle_) return;
  try {
    if constexpr (std::is_same_v<M, px4m::VehicleOdometry_>) vehicle_->on_odometry(from_msg(m));
    if constexpr (std::is_same_v<M, px4m::BatteryStatus_>) vehicle_->on_battery(from_msg(m));
    if constexpr (std::is_same_v<M, px4m::VehicleStatus_>) vehicle_->on_status(from_msg(m));
    if constexpr (std::is_same_v<M, px4m::VehicleCommandAck_>) vehicle_->on_ack(from_msg(m));
  } catch (const InputError& e) {
    // A sample the bridge cannot use is not telemetry: a stream of them ends as px4_stream_lost.
    if (bad_samples_[topic]++ == 0)
      spdlog::warn("uav: px4: ignored a {} sample: {}", topic, e.what());
    else
      spdlog::debug("uav: px4: ignored a {} sample: {}", topic, e.what());
  }
}

void Px4Bridge::send_command(const uav::Px4CommandOut& c) {
  if (!command_writer_->write(to_msg(c, unix_us(), system_id_))) spdlog::warn("uav: px4: vehicle_command not written");
}
void Px4Bridge::send_offboard_mode() { mode_writer_->write(offboard_mode_msg(unix_us())); }
void Px4Bridge::send_setpoint(const uav::Px4Setpoint& s) { setpoint_writer_->write(to_msg(s, unix_us())); }

double Px4Bridge::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double Px4Bridge::sim_s() const {
  if (!has_origin_) return 0.0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - origin_).count() * scale_;
}
void Px4Bridge::post(std::function<void()> fn) { asio::post(io_, std::move(fn)); }

}  // namespace rdv::uav_node
