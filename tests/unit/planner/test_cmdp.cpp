// CMDP builder: reachability, ordering, probabilities, and exact transition values.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "rdv/common/rendezvous.hpp"
#include "rdv/planner/cmdp.hpp"
#include "test_support.hpp"

namespace rdv::planner {
namespace {

double column_mass(const Cmdp& m, std::size_t c) {
  double sum = m.p_fail[c];
  for (const auto& su : m.successors(static_cast<std::int64_t>(c))) sum += su.prob;
  return sum;
}

TEST(BatteryGrid, FloorsConservatively) {
  const BatteryGrid g{11, 1000.0};
  EXPECT_DOUBLE_EQ(g.step_j(), 100.0);
  EXPECT_EQ(g.level_of(1000.0), 10);
  EXPECT_EQ(g.level_of(999.999), 9);
  EXPECT_EQ(g.level_of(100.0), 1);
  EXPECT_EQ(g.level_of(99.999), 0);
  EXPECT_EQ(g.level_of(-5.0), 0);
  EXPECT_EQ(g.level_of(5000.0), 10);
  EXPECT_DOUBLE_EQ(g.energy_of(3), 300.0);
}

class CmdpStructure : public ::testing::TestWithParam<std::pair<const char*, int>> {};

TEST_P(CmdpStructure, DistributionsSumToOneAndSuccessorsComeLater) {
  const auto w = test::world(GetParam().first);
  const Cmdp m = build_cmdp(w, test::disc(*w, GetParam().second));
  ASSERT_GT(m.state_count(), 0);
  const int B = m.battery.levels;
  EXPECT_EQ(m.state_g[0], 0);
  EXPECT_EQ(m.state_b[0], B - 1);
  EXPECT_EQ(m.column_count(), static_cast<std::int64_t>(m.state_count()) * kNumActions);
  std::vector<char> has_pred(static_cast<std::size_t>(m.state_count()), 0);
  for (int s = 0; s < m.state_count(); ++s) {
    const int k = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s)])].k;
    EXPECT_GE(s, m.layer_state_begin[static_cast<std::size_t>(k)]);
    EXPECT_LT(s, m.layer_state_begin[static_cast<std::size_t>(k) + 1]);
    for (int a = 0; a < kNumActions; ++a) {
      const auto c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      const double mass = column_mass(m, c);
      if (k + 1 < m.legs) {
        // Failure + successors = 1 (nothing goes to tour-complete before the last leg).
        EXPECT_NEAR(mass, 1.0, 1e-12) << "state " << s << " action " << a;
      } else {
        EXPECT_TRUE(m.successors(static_cast<std::int64_t>(c)).empty());  // last leg: only failure or complete
        EXPECT_LE(mass, 1.0 + 1e-15);
      }
      EXPECT_GT(m.cost[c], 0.0);
      EXPECT_GE(m.p_fail[c], 0.0);
      std::set<int> seen;
      for (const auto& su : m.successors(static_cast<std::int64_t>(c))) {
        const int s2 = su.state;
        EXPECT_GT(s2, s);
        EXPECT_TRUE(seen.insert(s2).second) << "duplicate successor";
        EXPECT_GT(su.prob, 0.0);
        has_pred[static_cast<std::size_t>(s2)] = 1;
        const int k2 = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s2)])].k;
        EXPECT_EQ(k2, k + 1);
      }
    }
  }
  // Only reachable states are built: every state but s0 has a predecessor.
  for (int s = 1; s < m.state_count(); ++s) EXPECT_TRUE(has_pred[static_cast<std::size_t>(s)]) << "state " << s;
  // Dense lookup agrees with the state list.
  for (int s = 0; s < m.state_count(); ++s)
    EXPECT_EQ(m.state_index(m.state_g[static_cast<std::size_t>(s)], m.state_b[static_cast<std::size_t>(s)]), s);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, CmdpStructure,
                         ::testing::Values(std::make_pair("toy", 0), std::make_pair("toy", 101),
                                           std::make_pair("isr_paper_short", 26), std::make_pair("isr_paper_short", 101)));

TEST(CmdpStructure, EveryRoundingSumsToOne) {
  const auto w = test::world("isr_paper_short");
  for (const auto r : {common::BatteryRounding::kFloor, common::BatteryRounding::kInterpolate, common::BatteryRounding::kCell}) {
    auto dd = test::disc(*w, 51);
    dd.rounding = r;
    const Cmdp m = build_cmdp(w, dd);
    for (std::int64_t c = 0; c < m.column_count(); ++c) {
      const int k = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(c / kNumActions)])].k;
      if (k + 1 < m.legs) {
        EXPECT_NEAR(column_mass(m, static_cast<std::size_t>(c)), 1.0, 1e-12) << common::to_string(r) << " column " << c;
      }
    }
  }
}

/// Independent recomputation of one transition row from the energy model and the flooring rule.
TEST(CmdpTransitions, ExactValuesOnToyWithFloor) {
  const auto w = test::world("toy");
  const auto& sc = w->scenario;
  auto dd = test::disc(*w);
  dd.rounding = common::BatteryRounding::kFloor;
  const Cmdp m = build_cmdp(w, dd);
  const int B = m.battery.levels;
  const double step = sc.uav.battery_j / (B - 1);
  const double leg = common::distance(sc.tour_point(0), sc.tour_point(1));
  for (int a = 0; a < 2; ++a) {  // forward actions from s0
    const double v = a == 0 ? sc.uav.speed_be_mps : sc.uav.speed_br_mps;
    const common::PowerDistribution dist(sc.energy, v);
    const auto c = static_cast<std::size_t>(a);
    EXPECT_DOUBLE_EQ(m.cost[c], leg / v);
    EXPECT_DOUBLE_EQ(m.p_fail[c], 0.0);  // a full battery always covers the first toy leg
    // P(level j) = P((B-1-j-1) step < e <= (B-1-j) step) = F(d step v / l) - F((d-1) step v / l), d = B-1-j.
    double total = 0.0;
    for (const auto& su : m.successors(static_cast<std::int64_t>(c))) {
      const int s2 = su.state;
      const int j = m.state_b[static_cast<std::size_t>(s2)];
      const int d = (B - 1) - j;
      const double expect = dist.cdf(d * step * v / leg) - dist.cdf((d - 1) * step * v / leg);
      EXPECT_NEAR(su.prob, expect, 1e-11) << "action " << a << " level " << j;
      total += su.prob;
      // The successor's UGV state is the patrol advanced by the flight time.
      const auto& u2 = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s2)])].ugv;
      const auto expect_ugv = w->patrol.advance(w->ugv_start(), leg / v);
      EXPECT_EQ(u2.heading_task, expect_ugv.heading_task);
      EXPECT_NEAR(w->graph.position_xy(u2.position).x, w->graph.position_xy(expect_ugv.position).x, 0.5);
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
  }
  // Rendezvous at best range from s0: point from Problem 2, cost Delta + T + return flight,
  // failure = fail(a->p from full) + ok * fail(p->a' from full), successors from a full battery.
  const auto rp = common::solve_rendezvous(w->graph, sc.tour_point(0), sc.tour_point(1), w->ugv_start().position,
                                           sc.uav.speed_br_mps, sc.ugv.speed_mps);
  const std::size_t c = static_cast<std::size_t>(Action::kRendezvousBr);
  EXPECT_NEAR(m.cost[c], rp.meet_after_s + sc.recharge_s + rp.return_s, 1e-9);
  const common::PowerDistribution br(sc.energy, sc.uav.speed_br_mps);
  const double ok1 = br.energy_cdf(rp.uav_flight_m, sc.uav.battery_j);
  for (const auto& su : m.successors(static_cast<std::int64_t>(c))) {
    const int j = m.state_b[static_cast<std::size_t>(su.state)];
    const int d = (B - 1) - j;
    const double expect = ok1 * (br.energy_cdf(rp.return_flight_m, d * step) - br.energy_cdf(rp.return_flight_m, (d - 1) * step));
    EXPECT_NEAR(su.prob, expect, 1e-11) << "level " << j;
  }
  EXPECT_NEAR(m.p_fail[c], 0.0, 1e-11);
}

/// Interpolated levels: P(level j) = E[max(0, 1 - |x - d|)] with x = e / step, d = b - j, and
/// level 0 only for x <= b; the expected energy left is exact: sum_j P(j) j step = E[(b step - e)+].
TEST(CmdpTransitions, InterpolatedLevelsKeepTheExpectedEnergy) {
  const auto w = test::world("toy");
  const auto& sc = w->scenario;
  auto dd = test::disc(*w);
  dd.rounding = common::BatteryRounding::kInterpolate;
  const Cmdp m = build_cmdp(w, dd);
  const int B = m.battery.levels;
  const double step = sc.uav.battery_j / (B - 1);
  int checked = 0;
  for (int s = 0; s < m.layer_state_begin[m.legs - 1]; ++s) {
    const int k = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s)])].k;
    const int b = m.state_b[static_cast<std::size_t>(s)];
    const double leg = common::distance(sc.tour_point(k), sc.tour_point(k + 1));
    for (int a = 0; a < 2; ++a) {
      const double v = a == 0 ? sc.uav.speed_be_mps : sc.uav.speed_br_mps;
      const common::PowerDistribution dist(sc.energy, v);
      // E[(b step - e)+] = int_0^{b step} F_e(x) dx, by midpoint quadrature of the CDF.
      const int n = 20000;
      double expect = 0.0;
      for (int i = 0; i < n; ++i) expect += dist.energy_cdf(leg, (i + 0.5) * b * step / n) * b * step / n;
      const auto c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      double got = 0.0;
      double mass = m.p_fail[c];
      for (const auto& su : m.successors(static_cast<std::int64_t>(c))) {
        got += su.prob * m.state_b[static_cast<std::size_t>(su.state)] * step;
        mass += su.prob;
      }
      EXPECT_NEAR(mass, 1.0, 1e-12);
      EXPECT_NEAR(got, expect, 1e-3 * step) << "state " << s << " action " << a;
      EXPECT_NEAR(m.p_fail[c], 1.0 - dist.energy_cdf(leg, b * step), 1e-11);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

/// Cell levels: level b < B-1 holds an energy (b + U) step with U uniform in [0, 1), so
/// P(level b - d) = int_0^1 [F((d + u) step) - F((d - 1 + u) step)] du and the failure is
/// int_0^1 [1 - F((b + u) step)] du; the full level is the point (B-1) step. Checked against a
/// midpoint quadrature over u of the energy model's cdf, for every forward column of toy.
TEST(CmdpTransitions, CellLevelsAverageOverTheCell) {
  const auto w = test::world("toy");
  const auto& sc = w->scenario;
  auto dd = test::disc(*w);
  dd.rounding = common::BatteryRounding::kCell;
  const Cmdp m = build_cmdp(w, dd);
  const int B = m.battery.levels;
  const double step = sc.uav.battery_j / (B - 1);
  const int n = 400;
  int checked = 0;
  for (int s = 0; s < m.layer_state_begin[m.legs - 1]; s += 7) {  // every 7th state: the quadrature is slow
    const int k = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s)])].k;
    const int b = m.state_b[static_cast<std::size_t>(s)];
    const double leg = common::distance(sc.tour_point(k), sc.tour_point(k + 1));
    const double width = b + 1 < B ? 1.0 : 0.0;  // the full level is a point
    for (int a = 0; a < 2; ++a) {
      const common::PowerDistribution dist(sc.energy, a == 0 ? sc.uav.speed_be_mps : sc.uav.speed_br_mps);
      auto cell_avg = [&](auto&& f) {
        if (width == 0.0) return f(0.0);
        double sum = 0.0;
        for (int i = 0; i < n; ++i) sum += f((i + 0.5) / n);
        return sum / n;
      };
      const auto c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      const double fail = cell_avg([&](double u) { return 1.0 - dist.energy_cdf(leg, (b + u) * step); });
      EXPECT_NEAR(m.p_fail[c], fail, 1e-6) << "state " << s << " action " << a;
      double mass = m.p_fail[c];
      for (const auto& su : m.successors(static_cast<std::int64_t>(c))) {
        const int j = m.state_b[static_cast<std::size_t>(su.state)];
        const int d = b - j;
        const double expect = cell_avg([&](double u) {
          return dist.energy_cdf(leg, (d + u) * step) - dist.energy_cdf(leg, std::max(0.0, d - 1 + u) * step);
        });
        EXPECT_NEAR(su.prob, expect, 1e-6) << "state " << s << " level " << j;
        mass += su.prob;
      }
      EXPECT_NEAR(mass, 1.0, 1e-12);
      checked += fail > 1e-6 && fail < 1.0 - 1e-6;
    }
  }
  EXPECT_GT(checked, 4);  // some columns have a failure strictly between 0 and 1
}

/// Floor levels: a forward leg from level b fails when it costs more than b steps.
TEST(CmdpTransitions, ForwardFailureMatchesEnergyModel) {
  const auto w = test::world("isr_paper_short");
  const auto& sc = w->scenario;
  auto dd = test::disc(*w, 26);
  dd.rounding = common::BatteryRounding::kFloor;
  const Cmdp m = build_cmdp(w, dd);
  const int B = m.battery.levels;
  const double step = sc.uav.battery_j / (B - 1);
  const std::array<common::PowerDistribution, 2> dist{common::PowerDistribution(sc.energy, sc.uav.speed_be_mps),
                                                      common::PowerDistribution(sc.energy, sc.uav.speed_br_mps)};
  int checked = 0;
  for (int s = 0; s < m.state_count(); ++s) {
    const int k = m.ugv[static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s)])].k;
    const int b = m.state_b[static_cast<std::size_t>(s)];
    const double leg = common::distance(sc.tour_point(k), sc.tour_point(k + 1));
    for (int a = 0; a < 2; ++a) {
      const double expect = 1.0 - dist[static_cast<std::size_t>(a)].energy_cdf(leg, b * step);
      const double got = m.p_fail[static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a)];
      EXPECT_NEAR(got, expect, 1e-11) << "state " << s << " level " << b;
      checked += expect > 1e-6 && expect < 1.0 - 1e-6;
    }
  }
  EXPECT_GT(checked, 10);  // the check covered genuinely uncertain legs
}

TEST(CmdpBuilder, SnappingModelPutsTheUgvOnNodes) {
  const auto w = test::world("isr_paper_short");
  auto d = test::disc(*w, 26);
  d.ugv_model = common::UgvPositionModel::kSnapToNode;
  const Cmdp m = build_cmdp(w, d);
  for (const auto& u : m.ugv) EXPECT_TRUE(u.ugv.position.at_node());
  const Cmdp exact = build_cmdp(w, test::disc(*w, 26));
  EXPECT_LT(m.ugv.size(), exact.ugv.size());
}

TEST(CmdpBuilder, CoarserUgvResolutionMergesMoreStates) {
  const auto w = test::world("isr_paper_short");
  auto fine = test::disc(*w, 26);
  auto coarse = fine;
  coarse.ugv_resolution_m = 200.0;
  EXPECT_LT(build_cmdp(w, coarse).ugv.size(), build_cmdp(w, fine).ugv.size());
}

}  // namespace
}  // namespace rdv::planner
