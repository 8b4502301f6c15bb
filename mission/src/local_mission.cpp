#include "rdv/mission/local_mission.hpp"

#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/streams.hpp"
#include "rdv/mission/mission_log.hpp"

namespace rdv::mission {

namespace {

MissionConfig mission_config(const LocalMissionOptions& opt) {
  MissionConfig c;
  c.seed = opt.seed;
  c.trial = opt.trial;
  c.announced = opt.disturbances.planner_part();  // what the planner is told
  c.time_decisions = false;                       // no one reads the planner's decision times here
  return c;
}

}  // namespace

LocalMission::LocalMission(const Decider& decider, LocalMissionOptions opt)
    : w_(decider.world()),
      opt_(std::move(opt)),
      cfg_(mission_config(opt_)),
      trees_(w_.graph),
      uav_vehicle_(uav::simulated_uav_config(w_.scenario, opt_.seed, opt_.trial, opt_.disturbances), scheduler_),
      recorder_(*this),
      uav_(w_.scenario, opt_.record_legs ? static_cast<uav::VehicleInterface&>(recorder_) : uav_vehicle_,
           {.on_state = [this](const uav::StateReport& s) { bus_.publish(s); },
            .on_rendezvous_status =
                [this](const uav::StatusReport& s) {
                  bus_.publish(RendezvousStatusIn{cfg_.uav_id, uav_plan_id_, s.t_s, s.status});
                },
            .on_finished =
                [this](const uav::MissionResult& r) {
                  // What the UAV node's outcome event carries (uav_agent/apps/rdv_uav_agent/conversions.cpp).
                  bus_.publish(UavOutcome{r.outcome, r.total_time_s, r.distance_m, r.energy_j, r.rendezvous_count, {}, r.reason});
                }},
           /*await_charger=*/true),
      ugv_vehicle_(w_, opt_.disturbances, &trees_),
      ugv_(w_, ugv_vehicle_, scheduler_,
           {.on_state = [this](const ugv::StateAnswer& a) { bus_.publish(a); },
            .on_rendezvous_status =
                [this](const ugv::StatusReport& s) {
                  bus_.publish(RendezvousStatusIn{cfg_.ugv_id, s.plan_id, s.t_s, s.status});
                }},
           &trees_),
      planner_(decider, cfg_,
               {.send_command = [this](const CommandOut& c) { bus_.publish(c); },
                .send_plan = [this](const PlanOut& p) { bus_.publish(p); },
                .log = opt_.log,
                .finished = {}}) {
  if (opt_.record_legs) legs_.resize(static_cast<std::size_t>(w_.scenario.legs()));
  planner_.use_path_trees(&trees_);
  wire();
}

void LocalMission::restart(std::uint64_t seed, std::uint64_t trial) {
  opt_.seed = cfg_.seed = seed;
  opt_.trial = cfg_.trial = trial;
  scheduler_.restart();
  bus_.restart();
  uav_vehicle_.restart(seed, trial);
  uav_.restart();
  ugv_vehicle_.restart();
  ugv_.restart();
  planner_.restart(seed, trial);
  uav_plan_id_ = 0;
  uav_plan_node_ = -1;
  for (auto& l : legs_) l.clear();
}

void LocalMission::broken(const char* core, const char* message, const std::string& why) const {
  throw Error(std::string("in-process mission (seed ") + std::to_string(opt_.seed) + ", trial " +
              std::to_string(opt_.trial) + "): the " + core + " rejected a " + message + ": " + why);
}

void LocalMission::LegRecorder::fly_to(const common::Vec2& target, double speed_mps,
                                       std::function<void(const uav::FlightResult&)> done) {
  // The leg as the simulated UAV flies it (one straight part, or two through an extra task point).
  const std::uint64_t j = m_.uav_vehicle_.legs_flown();
  m_.uav_vehicle_.fly_to(target, speed_mps, std::move(done));
  for (const common::LegFlight& f : m_.uav_vehicle_.last_leg_parts())
    m_.legs_.at(static_cast<std::size_t>(m_.uav_.k())).push_back({static_cast<int>(j), f});
}

// The subscriptions mirror the nodes: what each process reads and hands to its core.
void LocalMission::wire() {
  // UavState: the planner pairs decision points and logs phase changes; the UGV answers
  // decision points (planner/apps/rdv_planner/planner_node.cpp, ugv_agent/apps/rdv_ugv_agent/ugv_node.cpp).
  bus_.subscribe<uav::StateReport>([this](const uav::StateReport& s) {
    if (s.request_id == 0) {
      if (planner_.logging())
        planner_.note(mission_log::uav_state(s.t_s, static_cast<std::uint64_t>(s.k), s.energy_j, s.xy.x, s.xy.y,
                                             uav::to_string(s.phase)));
      return;
    }
    const std::string why = planner_.on_decision_point({s.request_id, s.k, s.t_s, s.energy_j, s.xy});
    if (!why.empty()) broken("planner", "UavState", why);
  });
  bus_.subscribe<uav::StateReport>([this](const uav::StateReport& s) {
    if (s.request_id == 0) return;
    const std::string why = ugv_.on_decision_point(s.k, s.t_s, s.request_id);
    if (!why.empty()) broken("UGV", "UavState", why);
  });
  // UgvState -> planner (the position normalized as planner/apps/rdv_planner/conversions.cpp does).
  bus_.subscribe<ugv::StateAnswer>([this](const ugv::StateAnswer& a) {
    const UgvReport r{a.t_s, {w_.graph.normalize(a.state.position), a.state.heading_task}};
    if (planner_.logging())
      planner_.note(mission_log::ugv_state(r.t_s, w_.graph.id(r.state.position.from), w_.graph.id(r.state.position.to),
                                           r.state.position.offset_m, static_cast<std::uint64_t>(r.state.heading_task),
                                           ugv::to_string(a.phase)));
    const std::string why = planner_.on_ugv_state(r);
    if (!why.empty()) broken("planner", "UgvState", why);
  });
  // UavCommand -> UAV and UGV.
  bus_.subscribe<CommandOut>([this](const CommandOut& c) {
    uav::Command cmd;
    cmd.request_id = c.request_id;
    cmd.k = c.k;
    cmd.action = c.action;
    cmd.rendezvous_xy = c.xy;
    if (c.rendezvous_node >= 0) cmd.rendezvous_node = w_.graph.id(c.rendezvous_node);
    cmd.meet_time_s = c.meet_time_s;
    cmd.off_model = c.off_model;
    const std::string why = uav_.on_command(cmd);
    if (!why.empty()) broken("UAV", "UavCommand", why);
    if (planner::is_rendezvous(c.action)) {
      uav_plan_id_ = c.plan_id;
      uav_plan_node_ = c.rendezvous_node;
    }
  });
  bus_.subscribe<CommandOut>([this](const CommandOut& c) {
    const std::string why = ugv_.on_command(c.k, c.request_id, planner::is_rendezvous(c.action));
    if (!why.empty()) broken("UGV", "UavCommand", why);
  });
  // RendezvousPlan -> UGV.
  bus_.subscribe<PlanOut>([this](const PlanOut& p) {
    const std::string why = ugv_.on_plan({p.plan_id, p.k, p.t_s, p.node, p.path, p.meet_time_s, p.recharge_s});
    if (!why.empty()) broken("UGV", "RendezvousPlan", why);
  });
  // The UGV's arrival at the UAV's current rendezvous -> UAV: it charges only then
  // (uav_agent/apps/rdv_uav_agent/uav_node.cpp).
  bus_.subscribe<RendezvousStatusIn>([this](const RendezvousStatusIn& s) {
    if (s.vehicle_id != cfg_.ugv_id || s.status != common::RendezvousStatus::kArrived || s.plan_id != uav_plan_id_ ||
        uav_.finished())  // depleted on its way there
      return;
    const std::string why = uav_.on_charger_arrived(w_.graph.id(uav_plan_node_), s.t_s);
    if (!why.empty()) broken("UAV", "RendezvousStatus", why);
  });
  // RendezvousStatus (both vehicles) and the UAV's outcome -> planner.
  bus_.subscribe<RendezvousStatusIn>([this](const RendezvousStatusIn& s) {
    if (planner_.finished()) return;
    const std::string why = planner_.on_rendezvous_status(s);
    if (!why.empty()) broken("planner", "RendezvousStatus", why);
  });
  bus_.subscribe<UavOutcome>([this](const UavOutcome& o) {
    const std::string why = planner_.on_uav_outcome(o);
    if (!why.empty()) broken("planner", "outcome", why);
  });
}

void LocalMission::run() {
  uav_.start();
  bus_.drain();
  while (!planner_.finished()) {
    if (!scheduler_.run_next())
      throw Error("in-process mission (seed " + std::to_string(opt_.seed) + ", trial " + std::to_string(opt_.trial) +
                  "): nothing left to run at t = " + std::to_string(scheduler_.now()) + " s and no outcome");
    bus_.drain();
  }
}

}  // namespace rdv::mission
