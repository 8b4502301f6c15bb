#pragma once

// The simulated UAV: the physics of the in-process physical simulator (docs/simulation.md).
// Leg j (0-based count of every leg flown: a forward action is one leg, a rendezvous two)
// draws its weight and wind with common::leg_draw(energy, seed, trial, j); its energy is
// common::leg_energy_j; it depletes when that exceeds the energy left, at
// leg start + (left / leg energy) * leg duration. Waiting on the ground costs nothing;
// recharging fills the battery.
//
// Disturbances (the UAV's part of common::Disturbances, unknown to the planner): with
// extra_task:K:X:Y the flight into tour node K+1 goes through (X, Y) first — still one leg j,
// flown as two straight parts with leg j's draw, so the energy of the extra distance follows
// the same model and no later leg's stream shifts; uav_energy_bias:F multiplies every leg's
// energy by F, uav_energy_bias_from:K:F that of the legs decided at tour node K or later.

#include <cstdint>
#include <functional>
#include <vector>

#include "rdv/common/disturbance.hpp"
#include "rdv/common/energy_model.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/uav/vehicle_interface.hpp"

namespace rdv::uav {

struct SimulatedUavConfig {
  common::EnergyParams energy;
  double battery_j = 0.0;
  common::Vec2 start;
  std::uint64_t seed = 1;
  std::uint64_t trial = 0;
  common::Disturbances disturbances;  ///< only the UAV's part is applied
};

/// The simulated UAV of `scenario` (energy, battery, start at tour node 0) for trial `trial`
/// of `seed`, under `disturbances` (checked against the scenario; InputError).
SimulatedUavConfig simulated_uav_config(const common::Scenario& scenario, std::uint64_t seed, std::uint64_t trial,
                                        const common::Disturbances& disturbances = {});

/// Pure physics of one leg (used by SimulatedUav and by the tests' reference).
FlightResult simulate_leg(const common::EnergyParams& p, std::uint64_t seed, std::uint64_t trial,
                          std::uint64_t leg, double start_time_s, double energy_j,
                          const common::Vec2& from, const common::Vec2& to, double speed_mps);

class SimulatedUav final : public VehicleInterface {
 public:
  SimulatedUav(SimulatedUavConfig cfg, Scheduler& scheduler);

  /// Back at the start with a full battery at time 0, as constructed, for trial `trial` of
  /// `seed` (the in-process simulator's next trial; the scheduler is restarted too), keeping
  /// the memory of its buffers.
  void restart(std::uint64_t seed, std::uint64_t trial);

  double sim_time_s() const override { return t_; }
  double energy_j() const override { return energy_; }
  common::Vec2 position() const override { return pos_; }

  void fly_to(const common::Vec2& target, double speed_mps,
              std::function<void(const FlightResult&)> done) override;
  void wait_until(double t_s, std::function<void()> done) override;
  void recharge(double duration_s, std::function<void()> done) override;

  void flying_into_tour_node(int k) override { into_node_ = k; }

  /// Legs flown so far (the next leg's index).
  std::uint64_t legs_flown() const { return leg_; }
  /// The straight parts of the last leg flown (two with an extra task point, else one).
  const std::vector<common::LegFlight>& last_leg_parts() const { return parts_; }

 private:
  SimulatedUavConfig cfg_;
  Scheduler& scheduler_;
  // The mission's state (restart() resets every member below).
  int into_node_ = -1;  ///< the next fly_to ends at this tour node (-1: a rendezvous point)
  int decision_node_ = 0;  ///< the tour node the UAV last flew into (whose decision a flight to a meeting point flies)
  std::vector<common::LegFlight> parts_;
  double t_ = 0.0;
  double energy_;
  common::Vec2 pos_;
  std::uint64_t leg_ = 0;
  bool depleted_ = false;
  /// The flight under way: its result and callback, run by the event at its end time (one at a
  /// time: the next fly_to comes from that callback or later).
  FlightResult flight_;
  std::function<void(const FlightResult&)> flight_done_;
};

}  // namespace rdv::uav
