// Rendezvous point, paper Problem 2 (common/src/rendezvous.cpp), against a brute force.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rdv/common/error.hpp"
#include "rdv/common/rendezvous.hpp"
#include "rdv/common/road_graph.hpp"
#include "rdv/common/scenario.hpp"
#include "test_support.hpp"

namespace rdv::common {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;

constexpr double kTie = 1e-9;

struct Brute {
  int node = -1;
  double objective = std::numeric_limits<double>::infinity();
  std::vector<double> objectives;  // per node (inf when unreachable)
  std::vector<double> flights;
};

/// Problem 2 by brute force, without ShortestPathTree: road distances from Floyd-Warshall
/// plus the offset along the UGV's edge; the minimum objective, ties (within 1e-9) broken by
/// the shorter UAV flight (within 1e-9), then by the lower node index.
Brute brute_force(const Scenario& s, const std::vector<std::vector<double>>& fw, const Vec2& a, const Vec2& a_next,
                  const RoadPosition& g, double v, double vg) {
  const std::size_t n = s.road_nodes.size();
  Brute out;
  out.objectives.assign(n, std::numeric_limits<double>::infinity());
  out.flights.assign(n, 0.0);
  for (std::size_t p = 0; p < n; ++p) {
    double dg;
    if (g.from == g.to) {
      dg = fw[static_cast<std::size_t>(g.from)][p];
    } else {
      const auto& xa = s.road_nodes[static_cast<std::size_t>(g.from)].xy;
      const auto& xb = s.road_nodes[static_cast<std::size_t>(g.to)].xy;
      const double len = std::hypot(xa.x - xb.x, xa.y - xb.y);
      dg = std::min(g.offset_m + fw[static_cast<std::size_t>(g.from)][p], (len - g.offset_m) + fw[static_cast<std::size_t>(g.to)][p]);
    }
    if (!std::isfinite(dg)) continue;
    const Vec2 xp = s.road_nodes[p].xy;
    const double fly = std::hypot(a.x - xp.x, a.y - xp.y);
    const double back = std::hypot(xp.x - a_next.x, xp.y - a_next.y);
    out.objectives[p] = std::max(dg / vg, fly / v) + back / v;
    out.flights[p] = fly;
  }
  for (std::size_t p = 0; p < n; ++p) out.objective = std::min(out.objective, out.objectives[p]);
  double best_fly = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < n; ++p)
    if (out.objectives[p] <= out.objective + kTie) best_fly = std::min(best_fly, out.flights[p]);
  for (std::size_t p = 0; p < n; ++p) {
    if (out.objectives[p] <= out.objective + kTie && out.flights[p] <= best_fly + kTie) {
      out.node = static_cast<int>(p);
      break;
    }
  }
  return out;
}

TEST(Rendezvous, MatchesBruteForceOnIsrPaper) {
  const Scenario s = load_scenario(test::scenario_path("isr_paper"));
  const RoadGraph g(s);
  const auto fw = test::floyd_warshall(s);
  // Bounding box of the road nodes and the task points.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  auto grow = [&](const Vec2& p) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  };
  for (const auto& n : s.road_nodes) grow(n.xy);
  for (const auto& p : s.uav.task_points) grow(p);
  std::mt19937_64 gen(2024);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1), unit(0.0, 1.0);
  const double vg = s.ugv.speed_mps;

  int instances = 0;
  int node_mismatch_ties = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec2 a{ux(gen), uy(gen)};
    const Vec2 a_next{ux(gen), uy(gen)};
    RoadPosition ugv;
    if (i % 10 == 0) {
      ugv = RoadPosition::at(static_cast<int>(gen() % s.road_nodes.size()));
    } else {
      const auto& e = s.road_edges[gen() % s.road_edges.size()];
      const bool flip = gen() % 2 == 1;
      ugv = {flip ? e.b : e.a, flip ? e.a : e.b, unit(gen) * e.length_m};
      if (ugv.offset_m <= 0.0) ugv.offset_m = 1.0;
    }
    for (double v : {s.uav.speed_be_mps, s.uav.speed_br_mps}) {
      SCOPED_TRACE("instance " + std::to_string(i) + " v " + std::to_string(v));
      const RendezvousPoint r = solve_rendezvous(g, a, a_next, ugv, v, vg);
      const Brute b = brute_force(s, fw, a, a_next, ugv, v, vg);
      ASSERT_GE(r.node, 0);
      ASSERT_GE(b.node, 0);
      const double obj = r.meet_after_s + r.return_s;
      EXPECT_NEAR(obj, b.objective, 1e-9);
      EXPECT_NEAR(b.objectives[static_cast<std::size_t>(r.node)], b.objective, 1e-9);
      if (r.node != b.node) {
        // Allowed only for an exact tie of objective and flight (within 1e-9).
        EXPECT_NEAR(b.objectives[static_cast<std::size_t>(r.node)], b.objectives[static_cast<std::size_t>(b.node)], kTie);
        EXPECT_NEAR(b.flights[static_cast<std::size_t>(r.node)], b.flights[static_cast<std::size_t>(b.node)], kTie);
        ++node_mismatch_ties;
      }
      // The reported parts are consistent with the chosen node.
      const Vec2 p = g.xy(r.node);
      EXPECT_DOUBLE_EQ(r.xy.x, p.x);
      EXPECT_DOUBLE_EQ(r.xy.y, p.y);
      EXPECT_NEAR(r.uav_flight_m, std::hypot(a.x - p.x, a.y - p.y), 1e-9);
      EXPECT_NEAR(r.return_flight_m, std::hypot(p.x - a_next.x, p.y - a_next.y), 1e-9);
      EXPECT_NEAR(r.return_s, r.return_flight_m / v, 1e-12);
      EXPECT_NEAR(r.meet_after_s, std::max(r.ugv_drive_m / vg, r.uav_flight_m / v), 1e-9);
      // The UGV path is a road path from its position to the node of length ugv_drive_m.
      ASSERT_FALSE(r.ugv_path.empty());
      EXPECT_EQ(r.ugv_path.back(), r.node);
      double len = 0.0;
      const int first = r.ugv_path.front();
      if (ugv.at_node()) {
        EXPECT_EQ(first, ugv.from);
      } else {
        ASSERT_TRUE(first == ugv.from || first == ugv.to);
        len += first == ugv.from ? ugv.offset_m : g.edge_length(ugv.from, ugv.to) - ugv.offset_m;
      }
      for (std::size_t k = 1; k < r.ugv_path.size(); ++k) {
        ASSERT_TRUE(g.has_edge(r.ugv_path[k - 1], r.ugv_path[k]));
        len += g.edge_length(r.ugv_path[k - 1], r.ugv_path[k]);
      }
      EXPECT_NEAR(len, r.ugv_drive_m, 1e-9);
      ++instances;
    }
  }
  EXPECT_EQ(instances, 600);
  RecordProperty("node_mismatch_ties", node_mismatch_ties);
}

// Two road nodes n0 (-500, 0) and n1 (500, 0) joined by a 1000 m road, the UGV at its middle:
// both nodes are 500 m of road away. `order` lists the ids in declaration order.
Scenario two_node_road(bool reversed) {
  json nodes = json::array({{{"id", "west"}, {"x", -500.0}, {"y", 0.0}}, {{"id", "east"}, {"x", 500.0}, {"y", 0.0}}});
  if (reversed) std::swap(nodes[0], nodes[1]);
  return parse_scenario(test::make_scenario_json(nodes, json::array({{"west", "east"}}), {"west", "east"}, "west"));
}

TEST(Rendezvous, ExactTieGoesToTheLowerNodeIndex) {
  for (bool reversed : {false, true}) {
    SCOPED_TRACE(reversed ? "east declared first" : "west declared first");
    const Scenario s = two_node_road(reversed);
    const RoadGraph g(s);
    // UAV above the middle, next point too: both nodes are equivalent in every respect.
    const RendezvousPoint r = solve_rendezvous(g, {0.0, 1000.0}, {0.0, 1000.0}, {0, 1, 500.0}, 14.0, 4.5);
    EXPECT_EQ(r.node, 0);
    EXPECT_EQ(g.id(r.node), reversed ? "east" : "west");
    EXPECT_DOUBLE_EQ(r.ugv_drive_m, 500.0);
    EXPECT_THAT(r.ugv_path, ElementsAre(0));
  }
}

TEST(Rendezvous, ObjectiveTieGoesToTheShorterUavFlight) {
  for (bool reversed : {false, true}) {
    SCOPED_TRACE(reversed ? "east declared first" : "west declared first");
    const Scenario s = two_node_road(reversed);
    const RoadGraph g(s);
    const int east = s.node_index("east");
    const int west = s.node_index("east") == 0 ? 1 : 0;
    // The UGV drive (500 m at 4.5 m/s = 111 s) dominates both meeting times, and a' = (0, 1000)
    // is equally far from both nodes, so the objectives are exactly equal; the UAV at (100, 0)
    // flies 400 m to east and 600 m to west: east wins whatever its index.
    const RoadPosition mid{west, east, 500.0};
    const RendezvousPoint r = solve_rendezvous(g, {100.0, 0.0}, {0.0, 1000.0}, mid, 14.0, 4.5);
    EXPECT_EQ(r.node, east);
    EXPECT_DOUBLE_EQ(r.uav_flight_m, 400.0);
    EXPECT_DOUBLE_EQ(r.meet_after_s, 500.0 / 4.5);
    EXPECT_DOUBLE_EQ(r.return_flight_m, std::hypot(500.0, 1000.0));
    // Mirror image: the UAV at (-100, 0) prefers west.
    EXPECT_EQ(solve_rendezvous(g, {-100.0, 0.0}, {0.0, 1000.0}, mid, 14.0, 4.5).node, west);
  }
}

TEST(Rendezvous, StrictlyBetterObjectiveBeatsTheShorterFlight) {
  const Scenario s = two_node_road(false);  // west = 0, east = 1
  const RoadGraph g(s);
  // The UGV is 1 mm closer to west: west's objective is smaller by 1e-3 / 4.5 s, far above
  // the tie tolerance, even though the UAV flight to east is shorter.
  const RendezvousPoint r = solve_rendezvous(g, {100.0, 0.0}, {0.0, 1000.0}, {0, 1, 499.999}, 14.0, 4.5);
  EXPECT_EQ(r.node, 0);
  EXPECT_NEAR(r.ugv_drive_m, 499.999, 1e-9);
  EXPECT_THAT(r.ugv_path, ElementsAre(0));
}

TEST(Rendezvous, HandComputedOnTheToyRoad) {
  const Scenario s = load_scenario(test::scenario_path("toy"));
  const RoadGraph g(s);
  // UGV on n0, UAV from (2000, 1500) to (2000, 2500) at 14 m/s. Candidates (drive, fly, back):
  //   n4 (2000,1000): 3000 m -> 666.7 s, fly 500, back 1500: 666.7 + 107.1 = 773.8 s
  //   n1 (1000,0):    1000 m -> 222.2 s, fly 1802.8 -> 128.8 s, back 2692.6 -> 192.3 s: 414.5 s
  //   n0 (0,0):          0 m,             fly 2500 -> 178.6 s, back 3201.6 -> 228.7 s: 407.3 s
  //   n2 (2000,0):    2000 m -> 444.4 s, back 2500 -> 178.6 s: 623.0 s
  const RendezvousPoint r = solve_rendezvous(g, {2000.0, 1500.0}, {2000.0, 2500.0}, RoadPosition::at(0), 14.0, 4.5);
  EXPECT_EQ(g.id(r.node), "n0");
  EXPECT_DOUBLE_EQ(r.ugv_drive_m, 0.0);
  EXPECT_NEAR(r.meet_after_s, 2500.0 / 14.0, 1e-12);
  EXPECT_NEAR(r.meet_after_s + r.return_s, (2500.0 + std::hypot(2000.0, 2500.0)) / 14.0, 1e-12);
  EXPECT_THAT(r.ugv_path, ElementsAre(0));
  // UGV at n2, UAV from (2000, 2000) to (2000, 3000) at 9.8 m/s: meeting at n2 costs
  // 2000/9.8 + 3000/9.8 = 510.2 s; at n4 the UAV waits for the UGV (1000 m = 222.2 s, flight
  // 1000 m = 102.0 s) and flies back 2000 m = 204.1 s: 426.3 s, the best.
  const RendezvousPoint q = solve_rendezvous(g, {2000.0, 2000.0}, {2000.0, 3000.0}, RoadPosition::at(2), 9.8, 4.5);
  EXPECT_EQ(g.id(q.node), "n4");
  EXPECT_NEAR(q.meet_after_s, 1000.0 / 4.5, 1e-12);
  EXPECT_NEAR(q.return_s, 2000.0 / 9.8, 1e-12);
  EXPECT_THAT(q.ugv_path, ElementsAre(2, 4));
}

// LIBRARY BUG (left failing on purpose): see ShortestPathTree.OutOfRangeSourceThrows.
// With the UGV "1500 m along" the 1000 m edge n0-n1, the solver returns a negative drive.
TEST(Rendezvous, OutOfRangeUgvPositionThrows) {
  const Scenario s = load_scenario(test::scenario_path("toy"));
  const RoadGraph g(s);
  EXPECT_THROW((void)solve_rendezvous(g, {0.0, 500.0}, {1500.0, 1500.0}, RoadPosition{0, 1, 1500.0}, 14.0, 4.5),
               rdv::InputError);
}

TEST(Rendezvous, UnreachableNodesAreNeverChosen) {
  json j = test::scenario_json("toy");
  // An isolated node right under the UAV, unreachable for the UGV.
  j["road_network"]["nodes"].push_back({{"id", "island"}, {"x", 1500.0}, {"y", 1500.0}});
  const Scenario s = parse_scenario(j);
  const RoadGraph g(s);
  const RendezvousPoint r = solve_rendezvous(g, {1500.0, 1500.0}, {1500.0, 1600.0}, RoadPosition::at(1), 14.0, 4.5);
  EXPECT_NE(g.id(r.node), "island");
  EXPECT_TRUE(std::isfinite(r.ugv_drive_m));
}

}  // namespace
}  // namespace rdv::common
