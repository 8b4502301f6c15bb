#include "rdv/uav/simulated_uav.hpp"

#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/streams.hpp"

namespace rdv::uav {

namespace {

FlightResult result_of(const std::vector<common::LegFlight>& parts, double start_time_s) {
  FlightResult r;
  r.end_time_s = start_time_s;
  for (const auto& f : parts) {
    r.leg_energy_j += f.energy_j;
    r.end_time_s += f.depleted ? f.flown_s : f.duration_s;
    r.distance_m += f.flown_m;
    r.energy_j = f.energy_after_j;
    r.depleted = f.depleted;
    r.position = f.depleted ? common::lerp(f.from, f.to, f.length_m > 0.0 ? f.flown_m / f.length_m : 0.0) : f.to;
    if (f.depleted) break;
  }
  return r;
}

}  // namespace

SimulatedUavConfig simulated_uav_config(const common::Scenario& sc, std::uint64_t seed, std::uint64_t trial,
                                        const common::Disturbances& disturbances) {
  common::check_disturbances(disturbances, sc);
  SimulatedUavConfig c;
  c.energy = sc.energy;
  c.battery_j = sc.uav.battery_j;
  c.start = sc.tour_point(0);
  c.seed = seed;
  c.trial = trial;
  c.disturbances = disturbances.uav_part();
  return c;
}

FlightResult simulate_leg(const common::EnergyParams& p, std::uint64_t seed, std::uint64_t trial,
                          std::uint64_t leg, double start_time_s, double energy_j,
                          const common::Vec2& from, const common::Vec2& to, double speed_mps) {
  // The physical simulator's leg physics (common/mission_physics), with leg j's draws.
  return result_of({common::fly_leg(p, from, to, speed_mps, energy_j, common::leg_draw(p, seed, trial, leg))},
                   start_time_s);
}

SimulatedUav::SimulatedUav(SimulatedUavConfig cfg, Scheduler& scheduler)
    : cfg_(std::move(cfg)), scheduler_(scheduler), energy_(cfg_.battery_j), pos_(cfg_.start) {
  if (!(cfg_.battery_j > 0.0)) throw InputError("simulated UAV: battery must be > 0 J");
}

void SimulatedUav::restart(std::uint64_t seed, std::uint64_t trial) {
  cfg_.seed = seed;
  cfg_.trial = trial;
  into_node_ = -1;
  decision_node_ = 0;
  parts_.clear();
  t_ = 0.0;
  energy_ = cfg_.battery_j;
  pos_ = cfg_.start;
  leg_ = 0;
  depleted_ = false;
  flight_ = {};
  flight_done_ = nullptr;
}

void SimulatedUav::fly_to(const common::Vec2& target, double speed_mps,
                          std::function<void(const FlightResult&)> done) {
  if (depleted_) throw InputError("simulated UAV: cannot fly, the battery is depleted");
  if (!(speed_mps > 0.0)) throw InputError("simulated UAV: speed must be > 0");
  const common::LegDraw draw = common::leg_draw(cfg_.energy, cfg_.seed, cfg_.trial, leg_++);
  // The tour node whose decision this leg flies: the one before the node it flies into, or (a flight
  // to a meeting point) the node the UAV last flew into.
  const int k = into_node_ >= 1 ? into_node_ - 1 : decision_node_;
  if (into_node_ >= 1) decision_node_ = into_node_;
  const double bias = cfg_.disturbances.uav_energy_factor(k);
  const common::ExtraTask* extra = into_node_ >= 1 ? cfg_.disturbances.extra_task_after(into_node_ - 1) : nullptr;
  into_node_ = -1;
  parts_.clear();
  if (extra) {
    // One leg in two straight parts through the extra point, both with leg j's draw.
    parts_.push_back(common::fly_leg(cfg_.energy, pos_, extra->xy, speed_mps, energy_, draw, bias));
    parts_.push_back(common::fly_leg(cfg_.energy, extra->xy, target, speed_mps, parts_[0].energy_after_j, draw, bias));
    if (parts_[0].depleted) parts_.pop_back();
  } else {
    parts_.push_back(common::fly_leg(cfg_.energy, pos_, target, speed_mps, energy_, draw, bias));
  }
  const FlightResult r = result_of(parts_, t_);
  t_ = r.end_time_s;
  energy_ = r.energy_j;
  pos_ = r.position;
  depleted_ = r.depleted;
  if (flight_done_) {  // a flight is still under way (not from the executor): its own event
    scheduler_.at_sim_time(t_, [done = std::move(done), r] { done(r); });
    return;
  }
  flight_ = r;
  flight_done_ = std::move(done);
  scheduler_.at_sim_time(t_, [this] {
    // Moved out first: the callback may fly the next leg.
    const std::function<void(const FlightResult&)> done_now = std::move(flight_done_);
    flight_done_ = nullptr;
    const FlightResult result = flight_;
    done_now(result);
  });
}

void SimulatedUav::wait_until(double t_s, std::function<void()> done) {
  if (t_s > t_) t_ = t_s;
  scheduler_.at_sim_time(t_, std::move(done));
}

void SimulatedUav::recharge(double duration_s, std::function<void()> done) {
  t_ += duration_s;
  energy_ = cfg_.battery_j;
  scheduler_.at_sim_time(t_, std::move(done));
}

}  // namespace rdv::uav
