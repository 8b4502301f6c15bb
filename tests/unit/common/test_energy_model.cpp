// Energy model: power polynomial, leg draws, PowerDistribution (common/src/energy_model.cpp).

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "rdv/common/energy_model.hpp"
#include "rdv/common/rng.hpp"

namespace rdv::common {
namespace {

constexpr std::uint64_t kSeed = 20240611;

TEST(EnergyModelPower, PolynomialAtHandComputedValues) {
  const EnergyParams p;
  // b = (-88.77, 3.53, -0.42, 0.043, 107.5, -2.74)
  // P(14, 2.3) = -88.77 + 49.42 - 82.32 + 117.992 + 247.25 - 88.228
  EXPECT_NEAR(power_w(p, 14.0, 2.3), 155.344, 1e-9);
  // P(9.8, 2.3) = -88.77 + 34.594 - 40.3368 + 40.471256 + 247.25 - 61.7596
  EXPECT_NEAR(power_w(p, 9.8, 2.3), 131.448856, 1e-9);
  EXPECT_NEAR(power_w(p, 0.0, 0.0), -88.77, 1e-12);
  // P(10, 2) = -88.77 + 35.3 - 42 + 43 + 215 - 54.8
  EXPECT_NEAR(power_w(p, 10.0, 2.0), 107.73, 1e-9);

  EnergyParams q;
  q.b = {1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  // 1 + 2*2 + 3*4 + 4*8 + 5*3 + 6*2*3
  EXPECT_DOUBLE_EQ(power_w(q, 2.0, 3.0), 1.0 + 4.0 + 12.0 + 32.0 + 15.0 + 36.0);
}

TEST(EnergyModelPower, AirspeedAndLegEnergy) {
  LegDraw d{2.3, 2.0, 0.0};
  EXPECT_DOUBLE_EQ(airspeed_mps(14.0, d), 16.0);  // tailwind component adds (paper's convention)
  d.wind_heading_rad = std::numbers::pi;
  EXPECT_NEAR(airspeed_mps(14.0, d), 12.0, 1e-12);
  d.wind_heading_rad = std::numbers::pi / 2.0;
  EXPECT_NEAR(airspeed_mps(14.0, d), 14.0, 1e-12);
  d = {2.3, 3.0, std::numbers::pi};
  EXPECT_NEAR(airspeed_mps(1.0, d), 2.0, 1e-12);  // |1 - 3|

  const EnergyParams p;
  const LegDraw calm{2.3, 0.0, 0.0};
  EXPECT_NEAR(leg_power_w(p, 14.0, calm), 155.344, 1e-9);
  EXPECT_NEAR(leg_energy_j(p, 14.0, 1400.0, calm), 155.344 * 100.0, 1e-7);  // P l / v
  const LegDraw windy{2.35, 1.0, 0.0};
  EXPECT_NEAR(leg_power_w(p, 9.8, windy), power_w(p, 10.8, 2.35), 1e-12);
  EXPECT_NEAR(leg_energy_j(p, 9.8, 2000.0, windy), power_w(p, 10.8, 2.35) * 2000.0 / 9.8, 1e-9);
}

TEST(EnergyModelDraw, UsesFourUniformsInTheDocumentedOrder) {
  const EnergyParams p;
  CounterRng a(kSeed, 3, 5);
  const LegDraw d = draw_leg(p, a);
  EXPECT_EQ(a.counter(), 4u);

  CounterRng b(kSeed, 3, 5);
  const double u1 = b.uniform(), u2 = b.uniform(), u3 = b.uniform(), u4 = b.uniform();
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  EXPECT_DOUBLE_EQ(d.weight_kg, 2.3 + 0.05 * z);
  EXPECT_DOUBLE_EQ(d.wind_speed_mps, 1.5 * std::pow(-std::log(u3), 1.0 / 3.0));
  EXPECT_DOUBLE_EQ(d.wind_heading_rad, 2.0 * std::numbers::pi * u4);
}

TEST(EnergyModelDraw, ReproducibleAndLegsDiffer) {
  const EnergyParams p;
  auto draw = [&](std::uint64_t seed, std::uint64_t trial, std::uint64_t leg) {
    CounterRng rng(seed, trial, leg);
    return draw_leg(p, rng);
  };
  auto same = [](const LegDraw& x, const LegDraw& y) {
    return x.weight_kg == y.weight_kg && x.wind_speed_mps == y.wind_speed_mps && x.wind_heading_rad == y.wind_heading_rad;
  };
  for (std::uint64_t t = 0; t < 20; ++t) {
    for (std::uint64_t j = 0; j < 20; ++j) {
      const LegDraw d = draw(kSeed, t, j);
      EXPECT_TRUE(same(d, draw(kSeed, t, j))) << "trial " << t << " leg " << j;
      EXPECT_FALSE(same(d, draw(kSeed, t, j + 1))) << "trial " << t << " leg " << j;
      EXPECT_FALSE(same(d, draw(kSeed, t + 1, j))) << "trial " << t << " leg " << j;
      EXPECT_FALSE(same(d, draw(kSeed + 1, t, j))) << "trial " << t << " leg " << j;
      // Every component differs, not just one.
      const LegDraw e = draw(kSeed, t, j + 1);
      EXPECT_NE(d.weight_kg, e.weight_kg);
      EXPECT_NE(d.wind_speed_mps, e.wind_speed_mps);
      EXPECT_NE(d.wind_heading_rad, e.wind_heading_rad);
    }
  }
}

TEST(EnergyModelDraw, SampleMomentsMatchTheInputs) {
  const EnergyParams p;
  constexpr int kN = 200000;
  double w1 = 0, w2 = 0, xi1 = 0, psi_min = 10, psi_max = -10, cos1 = 0;
  for (int i = 0; i < kN; ++i) {
    CounterRng rng(kSeed, static_cast<std::uint64_t>(i), 7);
    const LegDraw d = draw_leg(p, rng);
    w1 += d.weight_kg;
    w2 += d.weight_kg * d.weight_kg;
    xi1 += d.wind_speed_mps;
    cos1 += std::cos(d.wind_heading_rad);
    psi_min = std::min(psi_min, d.wind_heading_rad);
    psi_max = std::max(psi_max, d.wind_heading_rad);
    ASSERT_GE(d.wind_speed_mps, 0.0);
  }
  const double wm = w1 / kN;
  const double wsd = std::sqrt(w2 / kN - wm * wm);
  EXPECT_NEAR(wm, 2.3, 5 * 0.05 / std::sqrt(kN));
  EXPECT_NEAR(wsd, 0.05, 0.001);
  // Weibull(scale 1.5, shape 3): mean = 1.5 Gamma(4/3), sd = 1.5 sqrt(Gamma(5/3) - Gamma(4/3)^2) ~ 0.545.
  EXPECT_NEAR(xi1 / kN, 1.5 * std::tgamma(4.0 / 3.0), 5 * 0.55 / std::sqrt(kN));
  EXPECT_NEAR(cos1 / kN, 0.0, 5 * 0.71 / std::sqrt(kN));
  EXPECT_GE(psi_min, 0.0);
  EXPECT_LT(psi_max, 2.0 * std::numbers::pi);
}

// ---------------------------------------------------------------------------------------------
// PowerDistribution.

TEST(EnergyModelDistribution, MeanAndSdMatchThePaperModel) {
  const EnergyParams p;
  const PowerDistribution br(p, 14.0);
  const PowerDistribution be(p, 9.8);
  EXPECT_DOUBLE_EQ(br.speed_mps(), 14.0);
  EXPECT_DOUBLE_EQ(be.speed_mps(), 9.8);
  RecordProperty("mean_14", std::to_string(br.mean_w()));
  RecordProperty("sd_14", std::to_string(br.sd_w()));
  RecordProperty("mean_9_8", std::to_string(be.mean_w()));
  RecordProperty("sd_9_8", std::to_string(be.sd_w()));
  // Tolerance +-0.1 W on reference values 156.8 / 11.6 W (14 m/s) and 132.3 / 4.4 W (9.8 m/s).
  EXPECT_NEAR(br.mean_w(), 156.8, 0.1);
  EXPECT_NEAR(br.sd_w(), 11.6, 0.1);
  EXPECT_NEAR(be.mean_w(), 132.3, 0.1);
  EXPECT_NEAR(be.sd_w(), 4.4, 0.1);
}

TEST(EnergyModelDistribution, CdfIsMonotoneWithBoundedSupport) {
  const EnergyParams p;
  for (double v : {9.8, 14.0}) {
    SCOPED_TRACE(v);
    const PowerDistribution f(p, v);
    const double lo = f.support_lo_w();
    const double hi = f.support_hi_w();
    ASSERT_LT(lo, f.mean_w());
    ASSERT_GT(hi, f.mean_w());
    EXPECT_EQ(f.cdf(lo - 100.0), 0.0);
    EXPECT_EQ(f.cdf(lo - 1e-9), 0.0);
    EXPECT_EQ(f.cdf(lo), 0.0);
    EXPECT_EQ(f.cdf(hi), 1.0);
    EXPECT_EQ(f.cdf(hi + 1e-9), 1.0);
    EXPECT_EQ(f.cdf(hi + 100.0), 1.0);
    EXPECT_EQ(f.cdf(-1e300), 0.0);
    EXPECT_EQ(f.cdf(1e300), 1.0);
    double prev = 0.0;
    constexpr int kSteps = 100000;
    for (int i = 0; i <= kSteps; ++i) {
      const double x = (lo - 5.0) + (hi - lo + 10.0) * i / kSteps;
      const double c = f.cdf(x);
      ASSERT_GE(c, prev) << "x = " << x;
      ASSERT_LE(c, 1.0);
      prev = c;
    }
    EXPECT_GT(f.cdf(f.mean_w()), 0.3);
    EXPECT_LT(f.cdf(f.mean_w()), 0.7);
    // Chebyshev: at least 75 % of the mass within 2 sd of the mean.
    EXPECT_GE(f.cdf(f.mean_w() + 2 * f.sd_w()) - f.cdf(f.mean_w() - 2 * f.sd_w()), 0.75);
  }
}

/// Kolmogorov-Smirnov distance between F and the empirical CDF of `x` (sorted in place).
double ks_distance(std::vector<double>& x, const PowerDistribution& f) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double c = f.cdf(x[i]);
    d = std::max({d, c - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - c});
  }
  return d;
}

TEST(EnergyModelDistribution, KolmogorovSmirnovAgainstOneMillionDraws) {
  const EnergyParams p;
  constexpr int kN = 1000000;
  // 99.9 % critical value of the one-sample KS statistic: 1.95 / sqrt(n) = 0.00195.
  constexpr double kBound = 0.002;
  for (double v : {9.8, 14.0}) {
    SCOPED_TRACE(v);
    const PowerDistribution f(p, v);
    std::vector<double> x;
    x.reserve(kN);
    double sum = 0.0;
    double sum2 = 0.0;
    for (int i = 0; i < kN; ++i) {
      CounterRng rng(kSeed, static_cast<std::uint64_t>(i), 0);
      const double pw = leg_power_w(p, v, draw_leg(p, rng));
      x.push_back(pw);
      sum += pw;
      sum2 += pw * pw;
    }
    const double m = sum / kN;
    const double sd = std::sqrt(sum2 / kN - m * m);
    EXPECT_NEAR(m, f.mean_w(), 4.0 * sd / std::sqrt(kN));
    EXPECT_NEAR(sd, f.sd_w(), 0.02);
    EXPECT_GE(*std::min_element(x.begin(), x.end()), f.support_lo_w());
    EXPECT_LE(*std::max_element(x.begin(), x.end()), f.support_hi_w());
    const double ks = ks_distance(x, f);
    RecordProperty(v < 10 ? "ks_9_8" : "ks_14", std::to_string(ks));
    EXPECT_LT(ks, kBound) << "KS distance " << ks;
  }
}

TEST(EnergyModelDistribution, EnergyCdfIsPowerCdfAtEnergyTimesSpeedOverLength) {
  const EnergyParams p;
  for (double v : {9.8, 14.0}) {
    const PowerDistribution f(p, v);
    for (double l : {100.0, 1234.5, 3000.0, 6500.0}) {
      for (double e = 0.0; e <= 60000.0; e += 250.0) {
        EXPECT_DOUBLE_EQ(f.energy_cdf(l, e), f.cdf(e * v / l)) << "v " << v << " l " << l << " e " << e;
      }
      // The mean energy of the leg sits in the body of the distribution.
      const double mean_e = f.mean_w() * l / v;
      EXPECT_GT(f.energy_cdf(l, mean_e), 0.3);
      EXPECT_LT(f.energy_cdf(l, mean_e), 0.7);
    }
    // A zero-length leg costs nothing.
    EXPECT_EQ(f.energy_cdf(0.0, 0.0), 1.0);
    EXPECT_EQ(f.energy_cdf(0.0, -1.0), 0.0);
  }
}

TEST(EnergyModelDistribution, DeterministicAcrossConstructions) {
  const EnergyParams p;
  const PowerDistribution a(p, 14.0);
  const PowerDistribution b(p, 14.0);
  EXPECT_EQ(a.mean_w(), b.mean_w());
  EXPECT_EQ(a.sd_w(), b.sd_w());
  for (double x = a.support_lo_w(); x < a.support_hi_w(); x += 0.37) EXPECT_EQ(a.cdf(x), b.cdf(x));
}

TEST(EnergyModelDistribution, NoWindNoWeightSpreadIsAPointMass) {
  EnergyParams p;
  p.weight_sd_kg = 0.0;
  p.wind_scale_mps = 1e-12;
  const PowerDistribution f(p, 14.0);
  EXPECT_NEAR(f.mean_w(), 155.344, 1e-6);
  EXPECT_NEAR(f.sd_w(), 0.0, 1e-3);  // sqrt(E[P^2] - E[P]^2) cancels: ~5e-5 W of rounding
  EXPECT_EQ(f.cdf(155.344 - 1e-3), 0.0);
  EXPECT_EQ(f.cdf(155.344 + 1e-3), 1.0);
}

}  // namespace
}  // namespace rdv::common
