#pragma once

// The view model of rdv_view (docs/view.md): the state of one mission as its mission-log
// records tell it, and where the vehicles are at any sim time. No DDS and no HTTP: the live
// node feeds it the records the planner publishes (and the vehicles' state samples), the
// replay feeds it mission_log.jsonl, and the server asks it for JSON.
//
// Positions follow the mission's own rules (docs/simulation.md): the UAV flies straight legs
// at the speed of the decided action (a rendezvous: a -> p, wait for the UGV, recharge, p -> a');
// the UGV drives its patrol (common::UgvPatrol) from the last state it reported, or its detour
// (common::plan_detour / detour_state_at) from the state it had at a rendezvous decision.
// Everything runs on one thread (the node's io_context).

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/world.hpp"
#include "rdv/mission/mission_log.hpp"

namespace rdv::view {

/// The mission log's records and their checks (docs/mission_log.md): the view reads what the
/// planner writes through the same schema.
using mission::mission_log::check_record;
using mission::mission_log::parse_record;
using mission::mission_log::RecordError;

/// A vehicle's place at one sim time.
struct Pose {
  common::Vec2 xy;
  std::string phase;  ///< UAV: at_task_node, flying, to_rendezvous, waiting, charging, returning, completed, depleted;
                      ///< UGV: patrolling, detouring, waiting, charging
};

class MissionView {
 public:
  explicit MissionView(std::shared_ptr<const common::World> world);

  /// Ingests one checked record (parse_record / check_record), received at wall time `wall_s`
  /// (seconds on any steady clock; used only to pace the live sim time). Throws RecordError
  /// for a record that contradicts the scenario (unknown road node, k outside the tour,
  /// another scenario's announcement).
  void ingest(const nlohmann::json& record, double wall_s = 0.0);
  /// A live sample that is not a mission-log record, made by the node's conversions: a vehicle's
  /// state ("uav_state" / "ugv_state"), shown as its last report; or the planner's announcement
  /// topic ("mission_announced"), which stands in for the log's own announcement record until
  /// that arrives. Neither is counted or served as a record.
  void observe(const nlohmann::json& sample, double wall_s = 0.0);

  /// Where the UAV / UGV is at sim time `t_s` by the records ingested so far.
  Pose uav_at(double t_s) const;
  Pose ugv_at(double t_s) const;
  /// The UAV's state of charge [0, 1] last reported at or before `t_s` (1 before any report;
  /// 1 after a recharge ended).
  double soc_at(double t_s) const;

  /// Whether the positions at `t_s` wait on a decision not yet received: the mission is not
  /// over and `t_s` is past the end of the last decided leg (or no decision came yet). The
  /// positions are then the vehicles' course without it (the UAV at its task node, the UGV on
  /// its patrol), which the decision may change in hindsight.
  bool pending_at(double t_s) const;
  /// The latest sim time any record reports (0 before any).
  double latest_sim_time() const { return latest_t_; }
  /// The mission's end time (the outcome's total time), if the outcome came.
  std::optional<double> end_time() const;
  bool finished() const { return outcome_.has_value(); }
  /// The mission's pace (the announcement's time_scale; 0: event-driven or not announced).
  double time_scale() const { return time_scale_; }
  /// The sim time now in a live mission, from the wall clock: the pace applied to the
  /// earliest origin the records allow (a record of sim time t received at wall w says the
  /// mission's sim clock started at w - t / time_scale or earlier); event-driven: the latest
  /// sim time. Never past the end.
  double live_sim_time(double wall_s) const;

  /// The road network, the tour, the UGV's task nodes and the scenario (for the map).
  nlohmann::json scene() const;
  /// The mission at sim time `t_s`: both vehicles (x, y, phase), the state of charge, the
  /// decision in force with its probabilities, the risk bound, the rendezvous plan in force
  /// with the UGV's detour, counts, and the outcome once `t_s` reached it.
  nlohmann::json state(double t_s) const;
  /// The records ingested so far from index `from` on (each with its index "i").
  nlohmann::json records(std::size_t from) const;
  std::size_t record_count() const { return records_.size(); }
  const common::World& world() const { return *world_; }

 private:
  struct Decision {
    double t_s = 0.0;
    int k = 0;
    bool rendezvous = false;
    double speed_mps = 0.0;
    common::Vec2 from, to;  ///< tour points k and k + 1
    common::RendezvousPoint rp;
    common::UgvDetour detour;  ///< rendezvous only
    nlohmann::json record;
  };
  struct UgvAnchor {
    double t_s = 0.0;
    common::UgvState state;
  };

  common::UgvState ugv_state_of(const nlohmann::json& r, const std::string& where) const;
  void add_decision(const nlohmann::json& r, const std::string& where);
  void see_time(double t_s, double wall_s);
  void take_announcement(const nlohmann::json& r, const std::string& where);
  const Decision* decision_at(double t_s) const;
  Pose uav_flight_at(double t_s) const;
  common::UgvState ugv_road_state_at(double t_s, std::string* phase) const;

  std::shared_ptr<const common::World> world_;
  std::vector<nlohmann::json> records_;
  std::vector<Decision> decisions_;      ///< by k (sim time order)
  std::vector<UgvAnchor> ugv_anchors_;   ///< by sim time
  std::vector<std::pair<double, double>> soc_;  ///< (t, soc) reports, by sim time
  std::optional<nlohmann::json> announcement_;
  std::optional<nlohmann::json> outcome_;
  std::optional<nlohmann::json> last_uav_report_, last_ugv_report_;
  double time_scale_ = 0.0;
  double latest_t_ = 0.0;
  std::optional<double> origin_wall_s_;  ///< earliest wall time sim time 0 may have had
};

}  // namespace rdv::view
