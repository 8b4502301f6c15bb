#pragma once

// The rdv_ugv_agent process: the UGV executor with a simulated vehicle, wired to DDS on one
// Boost.Asio io_context through the vehicle node base (rdv/dds/vehicle_node.hpp: the
// announcement, the lifecycle, the checkpoint guards; listener callbacks only post onto the
// io_context). Restart and resume: the UGV is deterministic, so its checkpoint is the ordered
// list of the orders it took (decision points, commands, plans) plus the reports already sent,
// journaled at each event; a restarted agent re-applies it to a fresh vehicle, which then makes
// the very same state_at / execute calls and ends exactly where it was. A fleet's UGV
// (docs/distributed.md, "Fleets") serves every UAV its announcement binds to it through the fleet
// executor (rdv/ugv/shared_ugv.hpp); its orders name their UAV, its phase changes included.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include "conversions.hpp"
#include "rdv/common/world.hpp"
#include "rdv/dds/dds.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/dds/vehicle_node.hpp"
#include "rdv/ugv/shared_ugv.hpp"
#include "rdv/ugv/simulated_ugv.hpp"
#include "rdv/ugv/ugv_executor.hpp"

namespace rdv::ugv_node {

/// Paces sim time on the io_context (time scale 0: at once).
using AsioScheduler = dds::PacedScheduler<ugv::Scheduler>;

struct UgvOptions : dds::VehicleOptions {
  Ids ids{"team1", "ugv1", "uav1"};
};

class UgvNode final : public dds::VehicleNode {
 public:
  UgvNode(boost::asio::io_context& io, common::Scenario scenario, UgvOptions opt);
  ~UgvNode() override;

 private:
  using Input = std::variant<msg::UavState, msg::UavCommand, msg::RendezvousPlan>;
  void handle(const Input& in, const dds::Sender& from);
  /// The message type of `in`, as rejections name it.
  static const char* type_name(const Input& in);
  void start() override;
  /// The checkpoint's origin and orders applied again (nothing sent); false (and the node ends,
  /// exit 1) when an order no longer applies.
  bool replay_checkpoint();
  void dispatch(const Input& in, const dds::Sender& from);
  /// Applies one order to the executor; returns why it was rejected (empty: accepted, journaled).
  std::string apply(const nlohmann::json& order);
  void answer(const ugv::StateAnswer& a);
  void save();
  // A fleet's UGV (docs/distributed.md, "Fleets"): the UAVs bound to it share it, through the
  // fleet executor (rdv/ugv/shared_ugv.hpp); its orders name their UAV.
  void start_fleet();
  void dispatch_fleet(const Input& in, const dds::Sender& from);
  std::string apply_fleet(const nlohmann::json& order);
  /// The index of UAV `uav_id` among the UAVs bound to this UGV (-1: not one of them).
  int fleet_index(const std::string& uav_id) const;
  void fleet_answer(int uav, const ugv::StateAnswer& a);
  void fleet_status(int uav, const ugv::StatusReport& s);
  void fleet_clock();
  void reject(const std::string& what, const std::string& why, int k);

  std::unique_ptr<common::World> world_;
  Ids ids_;
  int chargers_ = 1;  ///< a fleet UGV's (the fleet scenario's)
  std::unique_ptr<AsioScheduler> scheduler_;
  std::unique_ptr<ugv::SimulatedUgv> vehicle_;
  std::unique_ptr<ugv::UgvExecutor> executor_;
  std::vector<std::string> fleet_uavs_;  ///< a fleet's: the UAVs bound to this UGV (announcement order)
  std::unique_ptr<ugv::SharedUgv> shared_;
  std::unique_ptr<ugv::FleetUgvExecutor> fleet_exec_;
  std::vector<std::optional<ugv::StateAnswer>> fleet_answers_;    ///< per UAV, its last answer
  std::vector<std::optional<ugv::StatusReport>> fleet_arrivals_;  ///< per UAV, its last arrival
  std::unique_ptr<boost::asio::steady_timer> clock_timer_;        ///< a paced fleet's clock
  std::deque<std::pair<Input, dds::Sender>> before_start_;  ///< inputs received before the node is active
  bool origin_set_ = false;

  // Restart and resume (the base keeps the checkpoint and the count of reports sent).
  nlohmann::json orders_ = nlohmann::json::array();  ///< accepted, in order (the checkpoint's journal)
  bool replaying_ = false;
  std::optional<ugv::StateAnswer> last_answer_;
  std::optional<ugv::StatusReport> last_arrival_;  ///< the last rendezvous arrival (sent again to a rejoining UAV)
  std::int64_t origin_unix_ns_ = 0;

  dds::Writer<msg::UgvState>* state_writer_ = nullptr;
  dds::Writer<msg::RendezvousStatus>* status_writer_ = nullptr;
  dds::Writer<msg::MissionEvent>* event_writer_ = nullptr;
};

}  // namespace rdv::ugv_node
