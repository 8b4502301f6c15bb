#pragma once

// Learning the UAV's energy multiplier in flight (docs/solver.md, "Learning the energy model"):
// the vehicle's true leg energy is F times the scenario's energy model, F unknown. Each flown
// leg gives a measured energy e (the battery before minus after, as the UAV reports it at its
// decision points) beside the model's mean energy of that leg, e_bar = mean power(v) l / v. The
// ratio y = e / e_bar has mean F and, under the energy model's own per-leg noise (weight and
// wind, energy_model.hpp), a relative sd c_v = sd power(v) / mean power(v); a measurement noise
// sigma_m (the battery's energy estimate, relative to the leg's energy) adds to it. With a
// normal prior F ~ N(mu_0, tau_0^2) and the likelihood y_j ~ N(F, s_j^2), s_j^2 = c_v^2 +
// sigma_m^2 (the noise at F = 1: a normal-normal, conjugate update), the posterior after legs
// j = 1..n is N(mu_n, tau_n^2) with
//   1 / tau_n^2 = 1 / tau_0^2 + sum_j 1 / s_j^2,   mu_n = tau_n^2 (mu_0 / tau_0^2 + sum_j y_j / s_j^2).
// No DDS, no mission state beyond the sums: the mission core (MissionPlanner) feeds it.

namespace rdv::planner {

/// The prior on the multiplier and the measurement noise (the documented defaults).
struct EnergyPrior {
  double mean = 1.0;              ///< mu_0: the scenario's energy model is right
  double sd = 0.05;               ///< tau_0: a vehicle within about +-10 % of its model (2 sd)
  double measurement_sd = 0.005;  ///< sigma_m: relative noise of a measured leg energy
};

/// The posterior on the energy multiplier F after the legs observed so far.
class EnergyEstimator {
 public:
  /// Throws InputError unless the prior's mean and sd are finite and > 0 and the measurement
  /// sd finite and >= 0.
  explicit EnergyEstimator(EnergyPrior prior = {});

  /// One leg: its measured energy [J], the model's mean energy of it [J] (> 0) and the model's
  /// relative per-leg sd c_v (>= 0). A leg with predicted_j <= 0 or a non-finite input is not
  /// an observation and is ignored (returns false).
  bool observe(double measured_j, double predicted_j, double model_cv);

  double mean() const { return weighted_ / precision_; }  ///< mu_n
  double sd() const;                                        ///< tau_n
  /// mu_n + z tau_n: the one-sided credible bound (z = 1.645: 95 %).
  double bound(double z) const { return mean() + z * sd(); }
  int legs() const { return legs_; }
  /// The last observation's ratio y = e / e_bar (0 before any).
  double last_ratio() const { return last_ratio_; }
  const EnergyPrior& prior() const { return prior_; }
  /// Back to the prior.
  void reset();

 private:
  EnergyPrior prior_;
  double precision_ = 0.0;  ///< 1 / tau_n^2
  double weighted_ = 0.0;   ///< mu_0 / tau_0^2 + sum_j y_j / s_j^2
  int legs_ = 0;
  double last_ratio_ = 0.0;
};

}  // namespace rdv::planner
