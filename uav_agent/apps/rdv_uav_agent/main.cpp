// rdv_uav_agent: the UAV process. Runs the simulated UAV through the mission executor and
// talks to the planner over Fast DDS. See docs/distributed.md.
#include <CLI/CLI.hpp>

#include <string>

#include "rdv/common/cli_checks.hpp"
#include "rdv/dds/agent_main.hpp"
#include "uav_node.hpp"

namespace {

using rdv::common::count_range;
using rdv::common::finite_range;

/// A PX4 namespace: empty, or names of A-Z a-z 0-9 _ separated by '/' (a leading '/' is dropped).
CLI::Validator px4_namespace() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!text.empty() && text[0] == '/') text.erase(0, 1);
        if (text.empty()) return {};
        if (text.back() == '/' || text.find("//") != std::string::npos) return "must be names separated by '/', got \"" + text + "\"";
        for (const unsigned char c : text)
          if (!(c < 0x80 && (std::isalnum(c) || c == '_' || c == '/'))) return "may hold only A-Z a-z 0-9 _ /, got \"" + text + "\"";
        return {};
      },
      "NAMESPACE");
}

void add_px4_options(CLI::App& app, rdv::uav_node::UavOptions& opt) {
  auto& p = opt.px4;
  app.add_option("--vehicle", opt.vehicle,
                 "The vehicle flown: sim (the simulated UAV) or px4 (PX4 in offboard mode over its uXRCE-DDS topics, "
                 "docs/px4.md)")
      ->check(CLI::IsMember({"sim", "px4"}))
      ->capture_default_str();
  app.add_option("--px4-namespace", p.topics.ns, "PX4's topic namespace (uxrce_dds_client -n), e.g. uav_1: rt/uav_1/fmu/...")
      ->transform(px4_namespace());
  app.add_option("--px4-topic-suffix", "TOPIC=SUFFIX: PX4's message-version suffix of one topic, e.g. "
                                       "battery_status=_v1 (repeatable)")
      ->each([&p](const std::string& spec) {
        const auto eq = spec.find('=');
        p.topics.suffix[spec.substr(0, eq)] = spec.substr(eq + 1);
      })
      ->check(CLI::Validator(
          [](std::string& spec) -> std::string {
            const auto eq = spec.find('=');
            if (eq == std::string::npos) return "expected TOPIC=SUFFIX, got \"" + spec + "\"";
            const std::string topic = spec.substr(0, eq), suffix = spec.substr(eq + 1);
            bool known = false;
            for (const auto t : rdv::px4_dds::kTopics) known = known || t == topic;
            if (!known)
              return "unknown PX4 topic \"" + topic + "\" (vehicle_odometry, battery_status, vehicle_status, "
                     "vehicle_command_ack, vehicle_command, offboard_control_mode, trajectory_setpoint)";
            for (const unsigned char c : suffix)
              if (!(c < 0x80 && (std::isalnum(c) || c == '_'))) return "suffix may hold only A-Z a-z 0-9 _, got \"" + suffix + "\"";
            return {};
          },
          "TOPIC=SUFFIX"))
      ->take_all()
      ->allow_extra_args(false);
  app.add_option("--px4-domain", p.domain, "DDS domain of PX4's agent (default: --domain)")->check(count_range(0, 232));
  app.add_option("--px4-origin", p.origin,
                 "X,Y: the scenario point [m] at PX4's local origin (NED 0, 0; default: the tour's start)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            try {
              rdv::uav_node::parse_origin(text);
            } catch (const rdv::Error& e) {
              return e.what();
            }
            return {};
          },
          "X,Y"));
  app.add_option("--px4-scale", p.scale, "NED metres per scenario metre (speeds scale alike)")
      ->check(finite_range(1e-4, 1e4))
      ->capture_default_str();
  app.add_option("--px4-altitude", p.altitude_m, "Flight altitude above PX4's origin [m]")
      ->check(finite_range(2.0, 1000.0, " m"))
      ->capture_default_str();
  app.add_option("--px4-acceptance-radius", p.acceptance_radius_m, "A leg ends within this horizontal distance [NED m]")
      ->check(finite_range(0.1, 1000.0, " m"))
      ->capture_default_str();
  app.add_option("--px4-setpoint-rate", p.setpoint_rate_hz,
                 "offboard_control_mode + trajectory_setpoint rate [Hz, wall] (PX4 leaves offboard below 2 Hz)")
      ->check(finite_range(10.0, 1000.0, " Hz"))
      ->capture_default_str();
  app.add_option("--px4-stream-timeout", p.stream_timeout_s,
                 "PX4's odometry, battery or status silent this long [s, wall]: px4_stream_lost, the mission aborts")
      ->check(finite_range(0.05, 3600.0, " s"))
      ->capture_default_str();
  app.add_option("--px4-ready-timeout", p.ready_timeout_s,
                 "At the mission's start, PX4's odometry, battery and status must all have come within this [s, wall]")
      ->check(finite_range(0.05, 3600.0, " s"))
      ->capture_default_str();
  app.add_option("--px4-ack-timeout", p.ack_timeout_s, "Wait this long [s, wall] for a vehicle_command_ack, then resend")
      ->check(finite_range(0.01, 60.0, " s"))
      ->capture_default_str();
  app.add_option("--px4-command-tries", p.command_tries, "Send a vehicle_command at most this often, then px4_command_timeout")
      ->check(count_range(1, 100))
      ->capture_default_str();
  app.add_option("--px4-system-id", p.system_id, "PX4's MAV_SYS_ID (the commands' target_system)")
      ->check(count_range(1, 255))
      ->capture_default_str();
  app.add_option("--battery-capacity-j", p.battery_capacity_j,
                 "Usable energy of PX4's full battery [J] (battery_status.remaining 1); default: the scenario's battery")
      ->check(finite_range(1.0, 1e10, " J"));
}

}  // namespace

int main(int argc, char** argv) {
  rdv::uav_node::UavOptions opt;
  return rdv::dds::agent_main<rdv::uav_node::UavNode>(
      argc, argv, rdv::dds::VehicleRole::kUav, opt, opt.ids.team_id, opt.ids.uav_id, [&](CLI::App& app) {
        app.add_option("--uav-id", opt.ids.uav_id, "This UAV's vehicle id")->check(rdv::common::identifier());
        app.add_option("--request-rendezvous-below", opt.request_rendezvous_below_soc,
                       "Ask the planner for a rendezvous at a decision point below this state of charge (0: never)")
            ->check(rdv::common::finite_range(0.0, 1.0));
        app.add_option("--charger-wait", opt.charger_wait_s,
                       "Landed at a rendezvous past the meet time, wait this long [s, wall] for the UGV's arrival, "
                       "then abort the mission (charger_missing)")
            ->check(rdv::dds::finite_in(rdv::dds::kMinWaitS, rdv::dds::kMaxWaitS))
            ->capture_default_str();
        add_px4_options(app, opt);
      });
}
