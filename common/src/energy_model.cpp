#include "rdv/common/energy_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace rdv::common {

double power_w(const EnergyParams& p, double v, double w) {
  const auto& b = p.b;
  return b[0] + v * (b[1] + v * (b[2] + v * b[3])) + b[4] * w + b[5] * v * w;
}

double airspeed_mps(double ground_speed_mps, const LegDraw& d) {
  return std::abs(ground_speed_mps + d.wind_speed_mps * std::cos(d.wind_heading_rad));
}

LegDraw draw_leg(const EnergyParams& p, CounterRng& rng) {
  const double u1 = rng.uniform();
  const double u2 = rng.uniform();
  const double u3 = rng.uniform();
  const double u4 = rng.uniform();
  LegDraw d;
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  d.weight_kg = p.weight_mean_kg + p.weight_sd_kg * z;
  d.wind_speed_mps = p.wind_scale_mps * std::pow(-std::log(u3), 1.0 / p.wind_shape);
  d.wind_heading_rad = 2.0 * std::numbers::pi * u4;
  return d;
}

double leg_power_w(const EnergyParams& p, double ground_speed_mps, const LegDraw& d) {
  return power_w(p, airspeed_mps(ground_speed_mps, d), d.weight_kg);
}

double leg_energy_j(const EnergyParams& p, double ground_speed_mps, double length_m, const LegDraw& d) {
  return leg_power_w(p, ground_speed_mps, d) * length_m / ground_speed_mps;
}

namespace {

constexpr int kXiPanels = 24;
constexpr int kPsiNodes = 32;
constexpr int kGridPoints = 2049;
constexpr double kTailSd = 7.5;

struct Component {
  double weight;
  double mean;
  double sd;
};

// Gauss-Legendre, 4 nodes on [-1, 1].
constexpr std::array<double, 4> kGlX{-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                     0.8611363115940526};
constexpr std::array<double, 4> kGlW{0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                     0.3478548451374538};

/// Standard normal CDF on [-kTailSd, kTailSd] by cubic Hermite interpolation of a table of
/// Phi and phi (error below 1e-13): the CDF build evaluates it tens of millions of times.
class NormalCdfTable {
 public:
  NormalCdfTable() {
    const int n = static_cast<int>(2 * kTailSd * kPerUnit) + 1;
    phi_.resize(static_cast<std::size_t>(n));
    pdf_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double z = -kTailSd + static_cast<double>(i) / kPerUnit;
      phi_[static_cast<std::size_t>(i)] = 0.5 * std::erfc(-z / std::numbers::sqrt2);
      pdf_[static_cast<std::size_t>(i)] = std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
    }
  }
  double operator()(double z) const {
    const double x = (z + kTailSd) * kPerUnit;
    if (x <= 0.0) return 0.0;
    const auto i = static_cast<std::size_t>(x);
    if (i + 1 >= phi_.size()) return 1.0;
    const double t = x - static_cast<double>(i);
    const double h = 1.0 / kPerUnit;
    const double t2 = t * t;
    const double t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * phi_[i] + (t3 - 2 * t2 + t) * h * pdf_[i] + (-2 * t3 + 3 * t2) * phi_[i + 1] +
           (t3 - t2) * h * pdf_[i + 1];
  }

 private:
  static constexpr double kPerUnit = 256.0;
  std::vector<double> phi_;
  std::vector<double> pdf_;
};

std::vector<Component> components(const EnergyParams& p, double v) {
  std::vector<Component> out;
  out.reserve(static_cast<std::size_t>(kXiPanels) * kGlX.size() * kPsiNodes);
  for (int panel = 0; panel < kXiPanels; ++panel) {
    const double a = static_cast<double>(panel) / kXiPanels;
    const double h = 1.0 / kXiPanels;
    for (std::size_t g = 0; g < kGlX.size(); ++g) {
      const double u = a + 0.5 * h * (kGlX[g] + 1.0);
      const double wu = 0.5 * h * kGlW[g];
      const double xi = p.wind_scale_mps * std::pow(-std::log1p(-u), 1.0 / p.wind_shape);
      for (int j = 0; j < kPsiNodes; ++j) {
        // cos(psi) is symmetric about pi: the midpoint rule on [0, pi) covers [0, 2 pi).
        const double psi = std::numbers::pi * (j + 0.5) / kPsiNodes;
        const double vin = std::abs(v + xi * std::cos(psi));
        const double base = power_w(p, vin, 0.0);
        const double slope = p.b[4] + p.b[5] * vin;
        out.push_back({wu / kPsiNodes, base + slope * p.weight_mean_kg, std::abs(slope) * p.weight_sd_kg});
      }
    }
  }
  return out;
}

}  // namespace

PowerDistribution::PowerDistribution(const EnergyParams& p, double v) : speed_(v) {
  static const NormalCdfTable normal_cdf;
  const auto comps = components(p, v);
  double m1 = 0.0;
  double m2 = 0.0;
  double wsum = 0.0;
  lo_ = std::numeric_limits<double>::infinity();
  hi_ = -lo_;
  for (const auto& c : comps) {
    wsum += c.weight;
    m1 += c.weight * c.mean;
    m2 += c.weight * (c.sd * c.sd + c.mean * c.mean);
    lo_ = std::min(lo_, c.mean - kTailSd * c.sd);
    hi_ = std::max(hi_, c.mean + kTailSd * c.sd);
  }
  mean_ = m1 / wsum;
  sd_ = std::sqrt(std::max(0.0, m2 / wsum - mean_ * mean_));
  if (!(hi_ > lo_)) {  // degenerate (no randomness): a narrow uniform around the mean
    lo_ = mean_ - 1e-9;
    hi_ = mean_ + 1e-9;
  }
  step_ = (hi_ - lo_) / (kGridPoints - 1);
  table_.assign(kGridPoints, 0.0);
  // Difference array for the mass of components entirely below a grid point.
  std::vector<double> below(kGridPoints + 1, 0.0);
  for (const auto& c : comps) {
    const double zlo = c.mean - kTailSd * c.sd;
    const double zhi = c.mean + kTailSd * c.sd;
    const int i0 = std::clamp(static_cast<int>(std::ceil((zlo - lo_) / step_)), 0, kGridPoints);
    const int i1 = std::clamp(static_cast<int>(std::floor((zhi - lo_) / step_)), -1, kGridPoints - 1);
    for (int i = i0; i <= i1; ++i) {
      const double x = lo_ + i * step_;
      table_[static_cast<std::size_t>(i)] +=
          c.sd > 0.0 ? c.weight * normal_cdf((x - c.mean) / c.sd)
                     : (x >= c.mean ? c.weight : 0.0);
    }
    below[static_cast<std::size_t>(std::max(i1 + 1, 0))] += c.weight;
  }
  double acc = 0.0;
  for (int i = 0; i < kGridPoints; ++i) {
    acc += below[static_cast<std::size_t>(i)];
    table_[static_cast<std::size_t>(i)] += acc;
  }
  const double t0 = table_.front();
  const double t1 = table_.back();
  for (auto& t : table_) t = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  for (std::size_t i = 1; i < table_.size(); ++i) table_[i] = std::max(table_[i], table_[i - 1]);
  table_.front() = 0.0;
  table_.back() = 1.0;
  integral_.assign(table_.size(), 0.0);
  for (std::size_t i = 1; i < table_.size(); ++i) integral_[i] = integral_[i - 1] + 0.5 * step_ * (table_[i - 1] + table_[i]);
}

double PowerDistribution::cdf_integral(double pw) const {
  if (!(pw > lo_)) return 0.0;
  if (pw >= hi_) return integral_.back() + (pw - hi_);
  const double x = (pw - lo_) / step_;
  const auto i = std::min(static_cast<std::size_t>(x), table_.size() - 2);
  const double t = x - static_cast<double>(i);
  return integral_[i] + step_ * (t * table_[i] + 0.5 * t * t * (table_[i + 1] - table_[i]));
}

double PowerDistribution::cdf(double pw) const {
  if (!(pw > lo_)) return 0.0;
  if (pw >= hi_) return 1.0;
  const double x = (pw - lo_) / step_;
  const auto i = static_cast<std::size_t>(x);
  if (i + 1 >= table_.size()) return 1.0;
  const double t = x - static_cast<double>(i);
  return table_[i] + t * (table_[i + 1] - table_[i]);
}

double PowerDistribution::energy_cdf(double length_m, double energy_j) const {
  if (length_m <= 0.0) return energy_j >= 0.0 ? 1.0 : 0.0;
  return cdf(energy_j * speed_ / length_m);
}

}  // namespace rdv::common
