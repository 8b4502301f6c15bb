#pragma once

#include <array>
#include <vector>

#include "rdv/common/rng.hpp"

namespace rdv::common {

/// Parameters of the stochastic power model (paper §V-B; docs/simulation.md).
struct EnergyParams {
  /// P(v, w) = b0 + b1 v + b2 v^2 + b3 v^3 + b4 w + b5 v w  [W], v airspeed [m/s], w weight [kg].
  std::array<double, 6> b{-88.77, 3.53, -0.42, 0.043, 107.5, -2.74};
  double weight_mean_kg = 2.3;
  double weight_sd_kg = 0.05;
  double wind_scale_mps = 1.5;  ///< Weibull scale a
  double wind_shape = 3.0;      ///< Weibull shape b
};

/// The random inputs of one leg.
struct LegDraw {
  double weight_kg = 0.0;
  double wind_speed_mps = 0.0;
  double wind_heading_rad = 0.0;
};

/// Power polynomial at airspeed `airspeed_mps` and weight `weight_kg`.
double power_w(const EnergyParams& p, double airspeed_mps, double weight_kg);

/// Airspeed v_inf = |v + xi cos(psi)| for ground speed v.
double airspeed_mps(double ground_speed_mps, const LegDraw& d);

/// Draws the random inputs of one leg from `rng` (exactly four uniforms, in a fixed order:
/// two for the weight (Box-Muller), one for the wind speed, one for the heading).
LegDraw draw_leg(const EnergyParams& p, CounterRng& rng);

/// Power of one leg flown at ground speed `speed` with the inputs `d`.
double leg_power_w(const EnergyParams& p, double ground_speed_mps, const LegDraw& d);

/// Energy of a leg of length `length_m` at ground speed `speed` with the inputs `d`: P l / v.
double leg_energy_j(const EnergyParams& p, double ground_speed_mps, double length_m, const LegDraw& d);

/// The distribution of leg power at one ground speed, computed deterministically by
/// quadrature: weight is Gaussian given the airspeed, so P | (xi, psi) is normal and
/// F(p) = E_{xi,psi}[Phi((p - m(xi,psi)) / s(xi,psi))]; xi is integrated by composite
/// Gauss-Legendre over its quantile, psi by the midpoint rule (spectrally accurate for a
/// periodic integrand). F is tabulated on a fine grid and linearly interpolated, and the
/// table is normalized so that it is itself an exact distribution (piecewise-uniform density,
/// support [lo, hi], each normal tail truncated at 7.5 sd).
class PowerDistribution {
 public:
  PowerDistribution(const EnergyParams& p, double ground_speed_mps);

  double speed_mps() const { return speed_; }
  double cdf(double power_w) const;
  double mean_w() const { return mean_; }
  double sd_w() const { return sd_; }
  double support_lo_w() const { return lo_; }
  double support_hi_w() const { return hi_; }

  /// P(energy of a leg of `length_m` <= e) = F(e v / l).
  double energy_cdf(double length_m, double energy_j) const;

  /// Integral of the CDF, int_{-inf}^{p} F(q) dq (exact for the tabulated distribution).
  double cdf_integral(double power_w) const;

 private:
  double speed_;
  double lo_ = 0.0;
  double hi_ = 0.0;
  double step_ = 0.0;
  double mean_ = 0.0;
  double sd_ = 0.0;
  std::vector<double> table_;
  std::vector<double> integral_;  ///< int_lo^{grid i} F
};

}  // namespace rdv::common
