// UGV patrol: cyclic, constant speed, on shortest road paths (common/src/ugv_motion.cpp).

#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "rdv/common/error.hpp"
#include "rdv/common/road_graph.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/common/ugv_motion.hpp"
#include "rdv/common/world.hpp"
#include "test_support.hpp"

namespace rdv::common {
namespace {

// The toy road: a line n0 (0,0) - n1 (1000,0) - n2 (2000,0) - n3 (3000,0) with a spur
// n2 - n4 (2000,1000). The UGV patrols n0 <-> n3 at 4.5 m/s from n0.
constexpr int n0 = 0, n1 = 1, n2 = 2, n3 = 3, n4 = 4;
constexpr double kV = 4.5;

std::unique_ptr<World> toy_world() { return std::make_unique<World>(load_scenario(test::scenario_path("toy"))); }

void expect_at(const RoadGraph& g, const UgvState& s, double x, double y, int heading, double tol = 1e-9) {
  const Vec2 p = g.position_xy(s.position);
  EXPECT_NEAR(p.x, x, tol);
  EXPECT_NEAR(p.y, y, tol);
  EXPECT_EQ(s.heading_task, heading);
}

TEST(UgvPatrol, StartOnTheFirstTaskNodeHeadsToTheSecond) {
  const auto w = toy_world();
  const UgvState s = w->ugv_start();
  EXPECT_TRUE(s.position.at_node());
  EXPECT_EQ(s.position.from, n0);
  EXPECT_EQ(s.heading_task, 1);  // toward n3
  EXPECT_DOUBLE_EQ(w->patrol.distance_to_task(s), 3000.0);
  // A start elsewhere heads to the first task node.
  const UgvState t = w->patrol.start(n1);
  EXPECT_EQ(t.heading_task, 0);
  EXPECT_DOUBLE_EQ(w->patrol.distance_to_task(t), 1000.0);
  EXPECT_DOUBLE_EQ(w->patrol.speed_mps(), kV);
  EXPECT_EQ(w->patrol.task_nodes(), (std::vector<int>{n0, n3}));
}

TEST(UgvPatrol, PositionsAfterGivenTimes) {
  const auto w = toy_world();
  const auto& g = w->graph;
  const UgvState s0 = w->ugv_start();

  // 100 s at 4.5 m/s on the 1000 m edge n0-n1: 450 m along it.
  const UgvState a = w->patrol.advance(s0, 100.0);
  EXPECT_EQ(a.position.from, n0);
  EXPECT_EQ(a.position.to, n1);
  EXPECT_NEAR(a.position.offset_m, 450.0, 1e-9);
  EXPECT_EQ(a.heading_task, 1);
  EXPECT_NEAR(w->patrol.distance_to_task(a), 2550.0, 1e-9);

  // 400 s: 1800 m, past n1, 800 m along n1-n2.
  const UgvState b = w->patrol.advance(s0, 400.0);
  EXPECT_EQ(b.position.from, n1);
  EXPECT_EQ(b.position.to, n2);
  EXPECT_NEAR(b.position.offset_m, 800.0, 1e-9);
  EXPECT_EQ(b.heading_task, 1);

  // Reaching n3 (3000 m) switches the heading to the next task, n0.
  const UgvState c = w->patrol.advance(s0, 3000.0 / kV);
  EXPECT_TRUE(c.position.at_node());
  EXPECT_EQ(c.position.from, n3);
  EXPECT_EQ(c.heading_task, 0);
  EXPECT_NEAR(w->patrol.distance_to_task(c), 3000.0, 1e-9);

  // 1000 s: 4500 m; it turned around at n3, the end of the line, and is 1500 m back.
  const UgvState d = w->patrol.advance(s0, 1000.0);
  expect_at(g, d, 1500.0, 0.0, 0);
  EXPECT_EQ(d.position.from, n2);
  EXPECT_EQ(d.position.to, n1);
  EXPECT_NEAR(d.position.offset_m, 500.0, 1e-9);

  // One full cycle (6000 m): back on n0, heading to n3 again.
  const UgvState e = w->patrol.advance(s0, 6000.0 / kV);
  expect_at(g, e, 0.0, 0.0, 1);
  EXPECT_TRUE(e.position.at_node());

  // Ten cycles and 100 s: as after 100 s.
  const UgvState f = w->patrol.advance(s0, 10.0 * 6000.0 / kV + 100.0);
  expect_at(g, f, 450.0, 0.0, 1, 1e-6);

  // Zero time: nothing moves.
  const UgvState z = w->patrol.advance(a, 0.0);
  expect_at(g, z, 450.0, 0.0, 1);
}

TEST(UgvPatrol, TurnsAroundInsideAnEdge) {
  const auto w = toy_world();
  const auto& g = w->graph;
  // 550 m past n1 on the edge n1 -> n0 (x = 450), heading to n3: it drives back toward n1.
  const UgvState s{{n1, n0, 550.0}, 1};
  EXPECT_NEAR(w->patrol.distance_to_task(s), 2550.0, 1e-9);
  const UgvState a = w->patrol.advance(s, 100.0);
  expect_at(g, a, 900.0, 0.0, 1);
  EXPECT_EQ(a.position.from, n1);
  EXPECT_EQ(a.position.to, n0);
  EXPECT_NEAR(a.position.offset_m, 100.0, 1e-9);
  const UgvState b = w->patrol.advance(s, 200.0);  // 900 m: through n1, 350 m toward n2
  expect_at(g, b, 1350.0, 0.0, 1);
  // Heading to n0 from the same point, it keeps going toward n0.
  const UgvState c = w->patrol.advance({{n1, n0, 550.0}, 0}, 100.0);
  expect_at(g, c, 0.0, 0.0, 1);  // 450 m: exactly on n0, which flips the heading to n3
  EXPECT_TRUE(c.position.at_node());
}

TEST(UgvPatrol, ThreeTaskNodesWithASpur) {
  // Patrol n0 -> n4 -> n3 -> n0: legs of 3000, 2000 and 3000 m.
  nlohmann::json j = test::scenario_json("toy");
  j["ugv"]["task_nodes"] = {"n0", "n4", "n3"};
  const World w(parse_scenario(j));
  const auto& g = w.graph;
  const UgvState s0 = w.ugv_start();
  EXPECT_EQ(s0.heading_task, 1);
  expect_at(g, w.patrol.advance(s0, 2500.0 / kV), 2000.0, 500.0, 1);   // on the spur, going up
  expect_at(g, w.patrol.advance(s0, 3000.0 / kV), 2000.0, 1000.0, 2);  // at n4, now toward n3
  expect_at(g, w.patrol.advance(s0, 3500.0 / kV), 2000.0, 500.0, 2);   // back down the spur
  expect_at(g, w.patrol.advance(s0, 4500.0 / kV), 2500.0, 0.0, 2);
  expect_at(g, w.patrol.advance(s0, 5000.0 / kV), 3000.0, 0.0, 0);     // at n3, now toward n0
  expect_at(g, w.patrol.advance(s0, 7000.0 / kV), 1000.0, 0.0, 0);
  expect_at(g, w.patrol.advance(s0, 8000.0 / kV), 0.0, 0.0, 1, 1e-6);  // full cycle
  expect_at(g, w.patrol.advance(s0, 3.0 * 8000.0 / kV + 2500.0 / kV), 2000.0, 500.0, 1, 1e-6);
  (void)n2;
}

TEST(UgvPatrol, SingleTaskNodeParks) {
  const auto w = toy_world();
  const UgvPatrol patrol(w->graph, {n3}, kV);
  const UgvState s0 = patrol.start(n0);
  EXPECT_EQ(s0.heading_task, 0);
  expect_at(w->graph, patrol.advance(s0, 100.0), 450.0, 0.0, 0);
  const UgvState parked = patrol.advance(s0, 1e6);
  EXPECT_TRUE(parked.position.at_node());
  EXPECT_EQ(parked.position.from, n3);
  EXPECT_TRUE(patrol.advance(parked, 50.0).position.at_node());
  EXPECT_THROW(UgvPatrol(w->graph, {}, kV), rdv::InputError);
}

TEST(UgvPatrol, AdvanceComposesOnIsrPaper) {
  const World w(load_scenario(test::scenario_path("isr_paper")));
  const auto& g = w.graph;
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> t(0.0, 30000.0);
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const double a = t(gen);
    const double b = t(gen);
    const UgvState base = w.patrol.advance(w.ugv_start(), t(gen));  // a random patrol state
    const UgvState once = w.patrol.advance(base, a + b);
    const UgvState twice = w.patrol.advance(w.patrol.advance(base, a), b);
    const Vec2 p = g.position_xy(once.position);
    const Vec2 q = g.position_xy(twice.position);
    ASSERT_LT(std::hypot(p.x - q.x, p.y - q.y), 1e-6) << "a " << a << " b " << b;
    ASSERT_EQ(once.heading_task, twice.heading_task) << "a " << a << " b " << b;
    // Positions stay valid road positions.
    EXPECT_NO_THROW((void)g.normalize(once.position));
    ++checked;
  }
  EXPECT_EQ(checked, 500);
}

TEST(UgvPatrol, ManySmallStepsEqualOneBigStep) {
  const World w(load_scenario(test::scenario_path("isr_paper")));
  const auto& g = w.graph;
  UgvState s = w.ugv_start();
  for (int i = 0; i < 2000; ++i) s = w.patrol.advance(s, 17.3);
  const UgvState one = w.patrol.advance(w.ugv_start(), 2000 * 17.3);
  const Vec2 p = g.position_xy(s.position);
  const Vec2 q = g.position_xy(one.position);
  EXPECT_LT(std::hypot(p.x - q.x, p.y - q.y), 1e-6);
  EXPECT_EQ(s.heading_task, one.heading_task);
}

TEST(UgvPatrol, DistanceToTaskDecreasesAtTheUgvSpeed) {
  const World w(load_scenario(test::scenario_path("isr_paper")));
  const auto fw = test::floyd_warshall(w.scenario);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> t(0.0, 30000.0);
  for (int i = 0; i < 300; ++i) {
    const UgvState s = w.patrol.advance(w.ugv_start(), t(gen));
    const double d = w.patrol.distance_to_task(s);
    // Independent value: min over the two ends of the UGV's edge, by Floyd-Warshall.
    const auto task = static_cast<std::size_t>(w.scenario.ugv.task_nodes[static_cast<std::size_t>(s.heading_task)]);
    const auto& p = s.position;
    const double expected =
        p.at_node() ? fw[static_cast<std::size_t>(p.from)][task]
                    : std::min(p.offset_m + fw[static_cast<std::size_t>(p.from)][task],
                               w.graph.edge_length(p.from, p.to) - p.offset_m + fw[static_cast<std::size_t>(p.to)][task]);
    ASSERT_NEAR(d, expected, 1e-6);
    const double dt = std::uniform_real_distribution<double>(0.0, 0.999)(gen) * d / w.scenario.ugv.speed_mps;
    const UgvState s2 = w.patrol.advance(s, dt);
    EXPECT_EQ(s2.heading_task, s.heading_task);
    EXPECT_NEAR(w.patrol.distance_to_task(s2), d - dt * w.scenario.ugv.speed_mps, 1e-6);
  }
}

TEST(UgvPatrol, IsrPaperCycleVisitsTheTasksInOrder) {
  const World w(load_scenario(test::scenario_path("isr_paper")));
  const auto fw = test::floyd_warshall(w.scenario);
  const auto& tasks = w.scenario.ugv.task_nodes;  // r16, r14, r32
  const double v = w.scenario.ugv.speed_mps;
  double at = 0.0;
  UgvState s = w.ugv_start();
  EXPECT_EQ(s.heading_task, 1);
  for (int k = 1; k <= 6; ++k) {
    const auto from = static_cast<std::size_t>(tasks[static_cast<std::size_t>((k - 1) % 3)]);
    const auto to = static_cast<std::size_t>(tasks[static_cast<std::size_t>(k % 3)]);
    at += fw[from][to] / v;
    const UgvState arrived = w.patrol.advance(w.ugv_start(), at);
    const Vec2 p = w.graph.position_xy(arrived.position);
    const Vec2 q = w.graph.xy(static_cast<int>(to));
    EXPECT_LT(std::hypot(p.x - q.x, p.y - q.y), 1e-6) << "arrival " << k;
    EXPECT_EQ(arrived.heading_task, (k + 1) % 3) << "arrival " << k;
  }
}

}  // namespace
}  // namespace rdv::common
