#include "rdv/uav/simulated_uav.hpp"

#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/streams.hpp"

namespace rdv::uav {

FlightResult simulate_leg(const common::EnergyParams& p, std::uint64_t seed, std::uint64_t trial,
                          std::uint64_t leg, double start_time_s, double energy_j,
                          const common::Vec2& from, const common::Vec2& to, double speed_mps) {
  // The physical simulator's leg physics (common/mission_physics), with leg j's draws.
  const common::LegFlight f = common::fly_leg(p, from, to, speed_mps, energy_j, common::leg_draw(p, seed, trial, leg));
  FlightResult r;
  r.leg_energy_j = f.energy_j;
  r.depleted = f.depleted;
  r.end_time_s = start_time_s + (f.depleted ? f.flown_s : f.duration_s);
  r.energy_j = f.energy_after_j;
  r.distance_m = f.flown_m;
  r.position = f.depleted ? common::lerp(from, to, f.length_m > 0.0 ? f.flown_m / f.length_m : 0.0) : to;
  return r;
}

SimulatedUav::SimulatedUav(SimulatedUavConfig cfg, Scheduler& scheduler)
    : cfg_(std::move(cfg)), scheduler_(scheduler), energy_(cfg_.battery_j), pos_(cfg_.start) {
  if (!(cfg_.battery_j > 0.0)) throw InputError("simulated UAV: battery must be > 0 J");
}

void SimulatedUav::fly_to(const common::Vec2& target, double speed_mps,
                          std::function<void(const FlightResult&)> done) {
  if (depleted_) throw InputError("simulated UAV: cannot fly, the battery is depleted");
  if (!(speed_mps > 0.0)) throw InputError("simulated UAV: speed must be > 0");
  const FlightResult r =
      simulate_leg(cfg_.energy, cfg_.seed, cfg_.trial, leg_++, t_, energy_, pos_, target, speed_mps);
  t_ = r.end_time_s;
  energy_ = r.energy_j;
  pos_ = r.position;
  depleted_ = r.depleted;
  scheduler_.at_sim_time(t_, [done = std::move(done), r] { done(r); });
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
