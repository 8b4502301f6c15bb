#pragma once

// The rdv_uav_agent process: the UAV mission executor with a simulated vehicle, wired to
// DDS on one Boost.Asio io_context through the vehicle node base (rdv/dds/vehicle_node.hpp:
// the announcement, the lifecycle, the checkpoint guards; listener callbacks only post onto the
// io_context). Restart and resume: the vehicle checkpoint (the commands applied, the reports
// already sent, the sim-time origin) is journaled at every event; a restarted agent replays it
// through the same physics (leg j always draws leg_draw(seed, 0, j)), so the vehicle is exactly
// where it was, and goes on.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include "conversions.hpp"
#include "px4_bridge.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/dds/dds.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/dds/vehicle_node.hpp"
#include "rdv/uav/mission_executor.hpp"
#include "rdv/uav/px4_vehicle.hpp"
#include "rdv/uav/simulated_uav.hpp"

namespace rdv::uav_node {

/// Paces sim time on the io_context: time scale 0 posts at once (event-driven), x > 0 fires
/// at origin + t / x of wall time.
using AsioScheduler = dds::PacedScheduler<uav::Scheduler>;

struct UavOptions : dds::VehicleOptions {
  Ids ids{"team1", "uav1"};
  double request_rendezvous_below_soc = 0.0;  ///< ask for a rendezvous below this state of charge (0: never)
  double charger_wait_s = 30.0;  ///< wall time waited for the UGV's arrival past the meet time (--charger-wait)
  std::string vehicle = "sim";   ///< --vehicle: sim (SimulatedUav) or px4 (Px4Vehicle over PX4's DDS topics, docs/px4.md)
  Px4Options px4;                ///< --px4-*, --battery-capacity-j
};

class UavNode final : public dds::VehicleNode {
 public:
  UavNode(boost::asio::io_context& io, common::Scenario scenario, UavOptions opt);
  ~UavNode() override;

 private:
  void start() override;
  void stop() override;
  void handle(const msg::UavCommand& m, const dds::Sender& from);
  void handle(const msg::RendezvousStatus& m, const dds::Sender& from);
  void charger_arrived(double t_s);
  void wait_for_charger();
  void apply(const uav::Command& c, std::uint64_t plan_id, bool replayed);
  void publish(const uav::StateReport& s);
  void save();
  void resend_pending();
  void send_event(const std::string& kind, const std::string& text, double t_s, int k,
                  const nlohmann::json& payload = {});
  void setup_px4(const UavOptions& opt);
  void px4_tick();
  void px4_fault(const uav::Px4Fault& f);

  common::Scenario sc_;
  Ids ids_;
  double request_rendezvous_below_soc_;
  double charger_wait_s_;
  std::unique_ptr<AsioScheduler> scheduler_;
  std::string vehicle_kind_;  ///< "sim" or "px4"
  std::unique_ptr<uav::SimulatedUav> sim_;
  uav::VehicleInterface* vehicle_ = nullptr;  ///< sim_ or px4_ (from start() on)
  // --vehicle px4: the DDS side, the state machine, its tick and its journal of manoeuvres done.
  std::unique_ptr<Px4Bridge> px4_bridge_;
  std::unique_ptr<uav::Px4Vehicle> px4_;
  boost::asio::steady_timer px4_timer_;
  std::chrono::steady_clock::duration px4_period_{};
  nlohmann::json px4_steps_ = nlohmann::json::array();
  bool executor_started_ = false;
  std::unique_ptr<uav::MissionExecutor> executor_;
  std::uint64_t rendezvous_plan_id_ = 0;  ///< of the rendezvous under way (its command's plan_id)
  std::string rendezvous_node_;           ///< its road node
  /// The UGV's last arrival report (plan id, sim time): it may come before the command it
  /// answers is applied (event-driven pacing, a replay after a restart).
  std::optional<std::pair<std::uint64_t, double>> ugv_arrival_;
  /// An arrival received before the mission started (checked once it has).
  /// The UGV's arrivals that came before the executor (its last one again, when this UAV joins; in
  /// a fleet also the other UAVs'): handled once it starts.
  std::vector<std::pair<msg::RendezvousStatus, dds::Sender>> early_arrivals_;
  boost::asio::steady_timer charger_timer_;  ///< --charger-wait, from the meet time on
  std::uint64_t last_applied_request_ = 0;
  std::map<std::uint64_t, std::chrono::steady_clock::time_point> sent_at_;  ///< request id -> wall time sent
  std::vector<double> round_trip_s_;  ///< decision point sent -> its command received, by decision
  std::vector<double> apply_s_;       ///< command received -> applied and its checkpoint record appended
  std::optional<std::chrono::steady_clock::time_point> received_;  ///< of the command being applied

  // Restart and resume (the base keeps the checkpoint and the count of reports sent).
  nlohmann::json commands_ = nlohmann::json::array();  ///< applied, in order (the checkpoint's journal)
  nlohmann::json charger_arrivals_ = nlohmann::json::array();  ///< the UGV's arrivals taken, in order (journaled)
  std::size_t replay_next_ = 0;                        ///< next journal command to re-apply
  std::int64_t origin_unix_ns_ = 0;  ///< wall time of sim time 0
  std::optional<uav::StateReport> pending_point_;
  std::optional<nlohmann::json> outcome_;

  dds::Writer<msg::UavState>* state_writer_ = nullptr;
  dds::Writer<msg::RendezvousStatus>* status_writer_ = nullptr;
  dds::Writer<msg::RendezvousRequest>* request_writer_ = nullptr;
  dds::Writer<msg::MissionEvent>* event_writer_ = nullptr;
};

/// Median and 99th percentile of `v` (nearest rank), in the same unit.
std::pair<double, double> median_p99(std::vector<double> v);

}  // namespace rdv::uav_node
