#include "rdv/mission/fleet_simulation.hpp"

#include <algorithm>
#include <optional>
#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/mission/fleet_mission.hpp"
#include "rdv/mission/mission_planner.hpp"
#include "rdv/mission/simulation.hpp"
#include "rdv/mission/sync_bus.hpp"
#include "rdv/uav/mission_executor.hpp"
#include "rdv/uav/simulated_uav.hpp"
#include "rdv/ugv/shared_ugv.hpp"

namespace rdv::mission {

namespace {

/// A message of UAV `uav`'s mission on the fleet's one bus.
template <class M>
struct Of {
  int uav = 0;
  M m;
};
/// The shared UGV's word to UAV `uav` that a charger is there for it at `t_s` (the UGV
/// executor's `arrived` status, sent once the UGV is at the point and a charger is free).
struct ChargerFree {
  std::uint64_t plan_id = 0;
  int node = -1;
  double t_s = 0.0;
};
using FleetBus = SyncBus<Of<uav::StateReport>, Of<UavOutcome>, Of<ChargerFree>>;

MissionConfig uav_config(const FleetSimUav& u, int index, const FleetSimUgv& g, std::uint64_t trial) {
  MissionConfig c;
  c.plan_id_base = fleet_plan_id_base(index);  // as the planner process numbers a fleet UAV's plans
  c.uav_id = u.uav_id;
  c.ugv_id = g.id;
  c.seed = u.seed;
  c.trial = trial;
  c.announced = u.disturbances.planner_part();
  c.time_decisions = false;
  return c;
}

/// The fleet's mission: per UAV its planner, executor and simulated UAV; per UGV one
/// ugv::SharedUgv (the shared UGV's rules, rdv/ugv/shared_ugv.hpp);
/// one clock and one bus. Restarted for every trial.
class FleetMission {
 public:
  /// `record_events`: every UAV keeps its legs, and its trial its decision events (as simulate_trial's).
  FleetMission(const FleetSimSetup& s, std::uint64_t trial, bool record_events = false)
      : setup_(s), record_(record_events) {
    const std::size_t n = s.uavs.size();
    if (n == 0) throw InputError("a fleet trial needs at least one UAV");
    ugv_world_.assign(s.ugvs.size(), nullptr);
    for (const auto& u : s.uavs) {
      if (!u.decider) throw InputError("a fleet trial's UAV has no decider");
      if (u.ugv < 0 || u.ugv >= static_cast<int>(s.ugvs.size())) throw InputError("a UAV is bound to an unknown UGV");
      if (!ugv_world_[static_cast<std::size_t>(u.ugv)]) ugv_world_[static_cast<std::size_t>(u.ugv)] = &u.decider->world();
    }
    for (std::size_t g = 0; g < s.ugvs.size(); ++g)
      ugvs_.push_back(ugv_world_[g] ? std::make_unique<ugv::SharedUgv>(*ugv_world_[g], s.ugvs[g].disturbances,
                                                                       s.ugvs[g].chargers)
                                    : nullptr);
    uavs_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) uavs_.push_back(std::make_unique<Uav>(*this, static_cast<int>(i), trial));
    wire();
  }

  void restart(std::uint64_t trial) {
    trial_ = trial;
    scheduler_.restart();
    bus_.restart();
    for (auto& g : ugvs_)
      if (g) g->restart();
    for (auto& u : uavs_) {
      u->vehicle.restart(setup_.uavs[static_cast<std::size_t>(u->i)].seed, trial);
      u->executor.restart();
      u->planner.restart(setup_.uavs[static_cast<std::size_t>(u->i)].seed, trial);
      u->plan.reset();
      u->plan_id = 0;
      u->plan_node = -1;
      for (auto& l : u->legs) l.clear();
    }
    coupling_ = {};
  }

  FleetTrial run() {
    for (auto& u : uavs_) u->executor.start();
    bus_.drain();
    for (;;) {
      bool all = true;
      for (auto& u : uavs_) all = all && u->planner.finished();
      if (all) break;
      if (!scheduler_.run_next())
        throw Error("in-process fleet mission (trial " + std::to_string(trial_) + "): nothing left to run at t = " +
                    std::to_string(scheduler_.now()) + " s and a UAV without an outcome");
      bus_.drain();
    }
    FleetTrial out;
    out.coupling = coupling_;
    out.coupling.rendezvous_per_ugv.assign(setup_.ugvs.size(), 0);
    for (std::size_t g = 0; g < ugvs_.size(); ++g)
      if (ugvs_[g]) out.coupling.rendezvous_per_ugv[g] = ugvs_[g]->rendezvous();
    for (auto& u : uavs_) out.uavs.push_back(result(*u));
    return out;
  }

 private:
  struct Uav {
    Uav(FleetMission& m, int index, std::uint64_t trial)
        : i(index),
          spec(m.setup_.uavs[static_cast<std::size_t>(index)]),
          w(spec.decider->world()),
          trees(w.graph),
          vehicle(uav::simulated_uav_config(w.scenario, spec.seed, trial, spec.disturbances.uav_part()), m.scheduler_),
          recorder(*this),
          executor(w.scenario, m.record_ ? static_cast<uav::VehicleInterface&>(recorder) : vehicle,
                   {.on_state = [&m, index](const uav::StateReport& s) { m.bus_.publish(Of<uav::StateReport>{index, s}); },
                    .on_rendezvous_status = {},
                    .on_finished =
                        [&m, index](const uav::MissionResult& r) {
                          m.bus_.publish(Of<UavOutcome>{
                              index, UavOutcome{r.outcome, r.total_time_s, r.distance_m, r.energy_j, r.rendezvous_count, {}, r.reason}});
                        },
                    .on_waiting_for_charger = {}},
                   /*await_charger=*/true),
          planner(*spec.decider, uav_config(spec, index, m.setup_.ugvs[static_cast<std::size_t>(spec.ugv)], trial),
                  // Carried out at once: the UGV's order is committed before any other UAV's
                  // decision point is answered (the decisions of one sim time in turn).
                  {.send_command = [&m, index](const CommandOut& c) { m.on_command(index, c); },
                   .send_plan = [&m, index](const PlanOut& p) { m.uavs_[static_cast<std::size_t>(index)]->plan = p; },
                   .log = {},
                   .finished = {}}) {
      planner.use_path_trees(&trees);
      if (m.record_) legs.resize(static_cast<std::size_t>(w.scenario.legs()));
    }
    /// Keeps every leg the simulated UAV flies by the tour node it was decided at, then flies it
    /// (LocalMission's record_legs).
    class LegRecorder final : public uav::VehicleInterface {
     public:
      explicit LegRecorder(Uav& u) : u_(u) {}
      double sim_time_s() const override { return u_.vehicle.sim_time_s(); }
      double energy_j() const override { return u_.vehicle.energy_j(); }
      common::Vec2 position() const override { return u_.vehicle.position(); }
      void fly_to(const common::Vec2& target, double speed_mps, std::function<void(const uav::FlightResult&)> done) override {
        const std::uint64_t j = u_.vehicle.legs_flown();
        u_.vehicle.fly_to(target, speed_mps, std::move(done));
        for (const common::LegFlight& f : u_.vehicle.last_leg_parts())
          u_.legs.at(static_cast<std::size_t>(u_.executor.k())).push_back({static_cast<int>(j), f});
      }
      void wait_until(double t_s, std::function<void()> done) override { u_.vehicle.wait_until(t_s, std::move(done)); }
      void recharge(double duration_s, std::function<void()> done) override { u_.vehicle.recharge(duration_s, std::move(done)); }
      void flying_into_tour_node(int k) override { u_.vehicle.flying_into_tour_node(k); }

     private:
      Uav& u_;
    };
    int i;
    const FleetSimUav& spec;
    const common::World& w;
    common::PathTreeCache trees;
    uav::SimulatedUav vehicle;
    LegRecorder recorder;
    uav::MissionExecutor executor;
    MissionPlanner planner;
    std::optional<PlanOut> plan;  ///< the plan of the command to come
    std::uint64_t plan_id = 0;    ///< the rendezvous under way
    int plan_node = -1;
    std::vector<std::vector<planner::LegRecord>> legs;  ///< by tour node (record_events only)
  };

  [[noreturn]] void broken(int i, const char* core, const char* message, const std::string& why) const {
    throw Error("in-process fleet mission (trial " + std::to_string(trial_) + ", " + setup_.uavs[static_cast<std::size_t>(i)].uav_id +
                "): the " + core + " rejected a " + message + ": " + why);
  }

  /// UAV i's command (and, for a rendezvous, its plan) carried out: the UAV flies, the UGV commits.
  void on_command(int i, const CommandOut& c) {
    Uav& u = *uavs_[static_cast<std::size_t>(i)];
      uav::Command cmd;
      cmd.request_id = c.request_id;
      cmd.k = c.k;
      cmd.action = c.action;
      cmd.rendezvous_xy = c.xy;
      if (c.rendezvous_node >= 0) cmd.rendezvous_node = u.w.graph.id(c.rendezvous_node);
      cmd.meet_time_s = c.meet_time_s;
      cmd.off_model = c.off_model;
      const std::string why = u.executor.on_command(cmd);
      if (!why.empty()) broken(i, "UAV", "UavCommand", why);
      if (!planner::is_rendezvous(c.action)) return;
      if (!u.plan || u.plan->plan_id != c.plan_id) broken(i, "UGV", "UavCommand", "no plan for the rendezvous");
      u.plan_id = c.plan_id;
      u.plan_node = c.rendezvous_node;
      ugv::SharedUgv& g = *ugvs_[static_cast<std::size_t>(u.spec.ugv)];
      const ugv::SharedUgv::Commit k = g.commit({u.plan->t_s, u.plan->node, u.plan->meet_time_s, u.plan->recharge_s});
      if (k.conflict) ++coupling_.conflicts;
      if (k.charger_wait_s > 0.0) {
        ++coupling_.charger_waits;
        coupling_.charger_wait_s += k.charger_wait_s;
      }
      coupling_.late_wait_s += std::max(0.0, k.charge_s - c.meet_time_s);
      const int idx = i;
      const ChargerFree f{c.plan_id, c.rendezvous_node, k.charger_s};
      scheduler_.at_sim_time(std::max(k.charger_s, c.t_s),
                             [this, idx, f] { bus_.publish(Of<ChargerFree>{idx, f}); });
      u.plan.reset();
  }

  void wire() {
    bus_.subscribe<Of<uav::StateReport>>([this](const Of<uav::StateReport>& e) {
      const uav::StateReport& s = e.m;
      if (s.request_id == 0) return;
      Uav& u = *uavs_[static_cast<std::size_t>(e.uav)];
      std::string why = u.planner.on_decision_point({s.request_id, s.k, s.t_s, s.energy_j, s.xy});
      if (!why.empty()) broken(e.uav, "planner", "UavState", why);
      // The UGV's answer at the decision point's time (normalized as the planner node does).
      const common::UgvState g = ugvs_[static_cast<std::size_t>(u.spec.ugv)]->answer(s.t_s);
      why = u.planner.on_ugv_state({s.t_s, {u.w.graph.normalize(g.position), g.heading_task}});
      if (!why.empty()) broken(e.uav, "planner", "UgvState", why);
    });
    bus_.subscribe<Of<ChargerFree>>([this](const Of<ChargerFree>& e) {
      Uav& u = *uavs_[static_cast<std::size_t>(e.uav)];
      if (e.m.plan_id != u.plan_id || u.executor.finished()) return;  // depleted on its way there
      const std::string why = u.executor.on_charger_arrived(u.w.graph.id(e.m.node), e.m.t_s);
      if (!why.empty()) broken(e.uav, "UAV", "RendezvousStatus", why);
    });
    bus_.subscribe<Of<UavOutcome>>([this](const Of<UavOutcome>& e) {
      const std::string why = uavs_[static_cast<std::size_t>(e.uav)]->planner.on_uav_outcome(e.m);
      if (!why.empty()) broken(e.uav, "planner", "outcome", why);
    });
  }

  /// UAV u's trial, as simulate_trial summarizes a single pair's (its events with record_events).
  planner::TrialResult result(const Uav& u) const {
    planner::TrialResult r = trial_result_of(u.planner, u.executor.result(), trial_,
                                             "fleet trial " + std::to_string(trial_) + ", " + u.spec.uav_id);
    if (record_) add_trial_events(r, u.planner, u.legs);
    return r;
  }

  const FleetSimSetup& setup_;
  bool record_ = false;
  std::uint64_t trial_ = 0;
  EventScheduler scheduler_;
  FleetBus bus_;
  std::vector<const common::World*> ugv_world_;  ///< per UGV: the world of a UAV bound to it (its road network and UGV)
  std::vector<std::unique_ptr<ugv::SharedUgv>> ugvs_;  ///< null for a UGV no UAV is bound to
  std::vector<std::unique_ptr<Uav>> uavs_;
  FleetTrialCoupling coupling_;
};

}  // namespace

FleetTrial simulate_fleet_trial(const FleetSimSetup& setup, std::uint64_t trial, bool record_events) {
  FleetMission m(setup, trial, record_events);
  m.restart(trial);
  return m.run();
}

std::vector<FleetTrial> simulate_fleet_batch(const FleetSimSetup& setup, std::uint64_t first_trial, int trials,
                                             int threads, const std::function<void(int, int)>& progress) {
  if (trials < 0) throw InputError("trials must be >= 0");
  std::vector<FleetTrial> out(static_cast<std::size_t>(trials));
  run_trials_in_parallel(trials, threads, progress, [&]() -> std::function<void(int)> {
    // One mission per thread, restarted per trial (made at its first trial).
    auto m = std::make_shared<std::unique_ptr<FleetMission>>();
    return [&out, &setup, first_trial, m](int i) {
      const std::uint64_t t = first_trial + static_cast<std::uint64_t>(i);
      if (!*m) *m = std::make_unique<FleetMission>(setup, t);
      (*m)->restart(t);
      out[static_cast<std::size_t>(i)] = (*m)->run();
    };
  });
  return out;
}

}  // namespace rdv::mission
