// Road graph, road positions and shortest-path trees (common/src/road_graph.cpp).

#include <cmath>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rdv/common/error.hpp"
#include "rdv/common/road_graph.hpp"
#include "rdv/common/scenario.hpp"
#include "test_support.hpp"

namespace rdv::common {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;

// A 300 x 400 rectangle A B C D with the diagonal A-C (500 m), a spur C-E (700 m) and an
// isolated node F:
//
//   D(0,400) --300-- C(300,400) ----700---- E(1000,400)
//      |          /    |
//     400     500     400                     F(5000,5000), no edges
//      |    /          |
//   A(0,0) ---300--- B(300,0)
enum : int { A = 0, B = 1, C = 2, D = 3, E = 4, F = 5 };

Scenario rectangle() {
  const json nodes = json::array({
      {{"id", "A"}, {"x", 0.0}, {"y", 0.0}},
      {{"id", "B"}, {"x", 300.0}, {"y", 0.0}},
      {{"id", "C"}, {"x", 300.0}, {"y", 400.0}},
      {{"id", "D"}, {"x", 0.0}, {"y", 400.0}},
      {{"id", "E"}, {"x", 1000.0}, {"y", 400.0}},
      {{"id", "F"}, {"x", 5000.0}, {"y", 5000.0}},
  });
  const json edges = json::array({{"A", "B"}, {"B", "C"}, {"C", "D"}, {"D", "A"}, {"A", "C"}, {"C", "E"}});
  return parse_scenario(test::make_scenario_json(nodes, edges, {"A", "E"}, "A"));
}

TEST(RoadGraph, NodesEdgesAndLengths) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  EXPECT_EQ(g.node_count(), 6);
  EXPECT_EQ(g.id(C), "C");
  EXPECT_DOUBLE_EQ(g.xy(E).x, 1000.0);
  EXPECT_DOUBLE_EQ(g.edge_length(A, C), 500.0);
  EXPECT_DOUBLE_EQ(g.edge_length(C, A), 500.0);
  EXPECT_DOUBLE_EQ(g.edge_length(C, E), 700.0);
  EXPECT_TRUE(g.has_edge(B, C));
  EXPECT_TRUE(g.has_edge(C, B));
  EXPECT_FALSE(g.has_edge(A, E));
  EXPECT_FALSE(g.has_edge(A, 99));
  EXPECT_FALSE(g.has_edge(-1, A));
  EXPECT_EQ(g.arcs(C).size(), 4u);
  EXPECT_TRUE(g.arcs(F).empty());
  EXPECT_THROW((void)g.edge_length(A, E), rdv::InputError);
  EXPECT_THROW((void)g.edge_length(A, 99), rdv::InputError);
}

TEST(RoadGraph, NormalizeCanonicalizesEndsAndRejectsBadPositions) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  auto same = [](const RoadPosition& p, const RoadPosition& q) {
    return p.from == q.from && p.to == q.to && p.offset_m == q.offset_m;
  };
  EXPECT_TRUE(same(g.normalize({A, B, 120.0}), {A, B, 120.0}));
  EXPECT_TRUE(same(g.normalize({A, B, 0.0}), RoadPosition::at(A)));
  EXPECT_TRUE(same(g.normalize({A, B, 300.0}), RoadPosition::at(B)));
  EXPECT_TRUE(same(g.normalize({A, B, 300.0 * (1.0 + 1e-13)}), RoadPosition::at(B)));  // rounding slack
  EXPECT_TRUE(same(g.normalize(RoadPosition::at(E)), RoadPosition::at(E)));
  EXPECT_TRUE(g.normalize({A, B, 300.0}).at_node());

  EXPECT_THROW((void)g.normalize({A, B, 300.5}), rdv::InputError);  // beyond the edge length
  EXPECT_THROW((void)g.normalize({B, A, 1000.0}), rdv::InputError);
  EXPECT_THROW((void)g.normalize({A, E, 10.0}), rdv::InputError);   // no edge A-E
  EXPECT_THROW((void)g.normalize({A, F, 0.0}), rdv::InputError);    // no edge A-F, even at offset 0
  EXPECT_THROW((void)g.normalize({A, 99, 1.0}), rdv::InputError);   // unknown node
  EXPECT_THROW((void)g.normalize({-1, A, 1.0}), rdv::InputError);
  EXPECT_THROW((void)g.normalize({A, B, -1.0}), rdv::InputError);   // negative offset
  EXPECT_THROW((void)g.normalize({A, B, std::nan("")}), rdv::InputError);
  EXPECT_THROW((void)g.normalize({A, A, 5.0}), rdv::InputError);    // at a node with an offset
  try {
    (void)g.normalize({A, B, 300.5});
  } catch (const rdv::InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("A-B"));
  }
}

TEST(RoadGraph, PositionXyInterpolatesAlongTheEdge) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  const Vec2 p = g.position_xy({A, C, 250.0});
  EXPECT_NEAR(p.x, 150.0, 1e-12);
  EXPECT_NEAR(p.y, 200.0, 1e-12);
  const Vec2 q = g.position_xy({C, A, 100.0});
  EXPECT_NEAR(q.x, 240.0, 1e-12);
  EXPECT_NEAR(q.y, 320.0, 1e-12);
  const Vec2 r = g.position_xy(RoadPosition::at(E));
  EXPECT_DOUBLE_EQ(r.x, 1000.0);
  EXPECT_DOUBLE_EQ(r.y, 400.0);
}

TEST(ShortestPathTree, FromANode) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  const ShortestPathTree t(g, RoadPosition::at(A));
  EXPECT_DOUBLE_EQ(t.distance_to(A), 0.0);
  EXPECT_DOUBLE_EQ(t.distance_to(B), 300.0);
  EXPECT_DOUBLE_EQ(t.distance_to(C), 500.0);  // the diagonal, not A-B-C or A-D-C (700)
  EXPECT_DOUBLE_EQ(t.distance_to(D), 400.0);
  EXPECT_DOUBLE_EQ(t.distance_to(E), 1200.0);
  EXPECT_EQ(t.distance_to(F), std::numeric_limits<double>::infinity());
  EXPECT_THAT(t.path_to(E), ElementsAre(A, C, E));
  EXPECT_THAT(t.path_to(B), ElementsAre(A, B));
  EXPECT_THAT(t.path_to(D), ElementsAre(A, D));
  EXPECT_THAT(t.path_to(A), ElementsAre(A));
  EXPECT_EQ(t.parent(A), -1);
  EXPECT_EQ(t.parent(C), A);
  EXPECT_EQ(t.parent(E), C);
  // Distances to positions inside edges.
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{C, E, 200.0}), 700.0);
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{E, C, 200.0}), 1000.0);
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{B, C, 300.0}), 600.0);  // via C: 500 + 100
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{B, C, 100.0}), 400.0);  // via B: 300 + 100
}

TEST(ShortestPathTree, FromAnInteriorEdgePosition) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  // 250 m from A toward B (50 m before B).
  const ShortestPathTree t(g, RoadPosition{A, B, 250.0});
  EXPECT_DOUBLE_EQ(t.distance_to(A), 250.0);
  EXPECT_DOUBLE_EQ(t.distance_to(B), 50.0);
  EXPECT_DOUBLE_EQ(t.distance_to(C), 450.0);  // via B (50 + 400), not via A (250 + 500)
  EXPECT_DOUBLE_EQ(t.distance_to(D), 650.0);  // via A (250 + 400), not via C (750)
  EXPECT_DOUBLE_EQ(t.distance_to(E), 1150.0);
  EXPECT_EQ(t.distance_to(F), std::numeric_limits<double>::infinity());
  EXPECT_THAT(t.path_to(E), ElementsAre(B, C, E));
  EXPECT_THAT(t.path_to(D), ElementsAre(A, D));
  EXPECT_THAT(t.path_to(B), ElementsAre(B));
  EXPECT_THAT(t.path_to(A), ElementsAre(A));
  EXPECT_EQ(t.parent(A), -1);
  EXPECT_EQ(t.parent(B), -1);
  // Positions on the source's own edge, in both orientations.
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{A, B, 100.0}), 150.0);
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{B, A, 100.0}), 50.0);  // 200 m from A
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{A, B, 250.0}), 0.0);
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{B, A, 50.0}), 0.0);
  // Positions elsewhere.
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{C, D, 100.0}), 550.0);
  EXPECT_DOUBLE_EQ(t.distance_to(RoadPosition{D, C, 100.0}), 650.0);  // via C (450 + 200), not via D (650 + 100)
}

TEST(ShortestPathTree, BothOrientationsOfTheSourceEdgeAgree) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  const ShortestPathTree t1(g, RoadPosition{A, B, 250.0});
  const ShortestPathTree t2(g, RoadPosition{B, A, 50.0});
  for (int n = 0; n < g.node_count(); ++n) EXPECT_EQ(t1.distance_to(n), t2.distance_to(n)) << g.id(n);
}

TEST(ShortestPathTree, MidpointOfTheSpur) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  const ShortestPathTree t(g, RoadPosition{C, E, 350.0});
  EXPECT_DOUBLE_EQ(t.distance_to(C), 350.0);
  EXPECT_DOUBLE_EQ(t.distance_to(E), 350.0);
  EXPECT_DOUBLE_EQ(t.distance_to(A), 850.0);
  EXPECT_DOUBLE_EQ(t.distance_to(B), 750.0);
  EXPECT_DOUBLE_EQ(t.distance_to(D), 650.0);
  EXPECT_THAT(t.path_to(A), ElementsAre(C, A));
  EXPECT_THAT(t.path_to(E), ElementsAre(E));
}

// LIBRARY BUG (left failing on purpose): ShortestPathTree (and so solve_rendezvous, which
// builds one from the UGV position it is given) does not validate its source. An offset
// beyond the edge length seeds the far end with a negative distance (300 - 1000 = -700 m
// here) and Dijkstra propagates it: distances and rendezvous drives come out negative instead
// of the InputError that RoadGraph::normalize throws for the same position (the project's rule: bad
// input throws a typed exception).
TEST(ShortestPathTree, OutOfRangeSourceThrows) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  EXPECT_THROW(ShortestPathTree(g, RoadPosition{A, B, 1000.0}), rdv::InputError);
  EXPECT_THROW(ShortestPathTree(g, RoadPosition{A, B, -50.0}), rdv::InputError);
}

TEST(ShortestPathTree, MatchesFloydWarshallOnIsrPaper) {
  const Scenario s = load_scenario(test::scenario_path("isr_paper"));
  const RoadGraph g(s);
  const auto fw = test::floyd_warshall(s);
  std::mt19937_64 gen(7);
  for (int src = 0; src < g.node_count(); ++src) {
    const ShortestPathTree t(g, RoadPosition::at(src));
    for (int n = 0; n < g.node_count(); ++n) {
      ASSERT_NEAR(t.distance_to(n), fw[static_cast<std::size_t>(src)][static_cast<std::size_t>(n)], 1e-9);
      // path_to is a real road path of that length.
      const auto path = t.path_to(n);
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.front(), src);
      EXPECT_EQ(path.back(), n);
      double len = 0.0;
      for (std::size_t i = 1; i < path.size(); ++i) {
        ASSERT_TRUE(g.has_edge(path[i - 1], path[i]));
        len += g.edge_length(path[i - 1], path[i]);
      }
      EXPECT_NEAR(len, t.distance_to(n), 1e-9);
    }
  }
  // From interior positions: min over both ends.
  for (int trial = 0; trial < 200; ++trial) {
    const auto& e = s.road_edges[gen() % s.road_edges.size()];
    const double off = std::uniform_real_distribution<double>(0.0, e.length_m)(gen);
    const ShortestPathTree t(g, RoadPosition{e.a, e.b, off});
    for (int n = 0; n < g.node_count(); ++n) {
      const double expected = std::min(off + fw[static_cast<std::size_t>(e.a)][static_cast<std::size_t>(n)],
                                       (e.length_m - off) + fw[static_cast<std::size_t>(e.b)][static_cast<std::size_t>(n)]);
      ASSERT_NEAR(t.distance_to(n), expected, 1e-9);
    }
  }
}

/// Every tree of the cache equals a tree built afresh from the same source, bit for bit: on a
/// first use, on a hit, after the cache started afresh at its capacity, and for a source given
/// un-normalized (an end offset, the reversed edge).
TEST(PathTreeCache, ACachedTreeEqualsAFreshOne) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  std::mt19937_64 gen(11);
  std::vector<RoadPosition> sources;
  for (int n = 0; n < g.node_count(); ++n) sources.push_back(RoadPosition::at(n));
  for (int i = 0; i < 40; ++i) {
    const auto& e = s.road_edges[gen() % s.road_edges.size()];
    const double off = std::uniform_real_distribution<double>(0.0, e.length_m)(gen);
    sources.push_back(i % 2 ? RoadPosition{e.a, e.b, off} : RoadPosition{e.b, e.a, e.length_m - off});
  }
  sources.push_back(RoadPosition{A, B, 0.0});    // = at(A)
  sources.push_back(RoadPosition{A, B, 300.0});  // = at(B)
  auto expect_equal = [&](const ShortestPathTree& got, const RoadPosition& src) {
    const ShortestPathTree fresh(g, src);
    for (int n = 0; n < g.node_count(); ++n) {
      ASSERT_EQ(got.distance_to(n), fresh.distance_to(n));
      ASSERT_EQ(got.parent(n), fresh.parent(n));
      ASSERT_EQ(got.path_to(n), fresh.path_to(n));
      EXPECT_TRUE(got.path_equals(n, fresh.path_to(n)));
    }
    for (const auto& p : sources) ASSERT_EQ(got.distance_to(p), fresh.distance_to(p));
  };
  for (std::size_t capacity : {std::size_t{4096}, std::size_t{7}}) {
    PathTreeCache cache(g, capacity);
    for (int round = 0; round < 3; ++round)
      for (const auto& src : sources) {
        expect_equal(cache.tree(src), src);
        if (::testing::Test::HasFatalFailure()) return;
        EXPECT_LE(cache.size(), capacity);
      }
    if (capacity == 4096) {
      // Every source but the two end offsets (the same trees as at(A), at(B)) built once.
      EXPECT_EQ(cache.misses(), sources.size() - 2);
      EXPECT_EQ(cache.hits(), 3 * sources.size() - cache.misses());
    }
  }
  PathTreeCache cache(g);
  EXPECT_THROW((void)cache.tree(RoadPosition{A, E, 1.0}), rdv::InputError);  // no such edge
  EXPECT_THROW((void)cache.tree(RoadPosition{A, B, -1.0}), rdv::InputError);
}

TEST(ShortestPathTree, PathEqualsIsTheComparisonWithPathTo) {
  const Scenario s = rectangle();
  const RoadGraph g(s);
  const ShortestPathTree t(g, RoadPosition{A, B, 250.0});
  EXPECT_TRUE(t.path_equals(E, {B, C, E}));
  EXPECT_FALSE(t.path_equals(E, {C, E}));
  EXPECT_FALSE(t.path_equals(E, {A, B, C, E}));
  EXPECT_FALSE(t.path_equals(E, {B, A, E}));
  EXPECT_FALSE(t.path_equals(E, {}));
  std::vector<int> out = {9, 9, 9, 9, 9};
  t.path_to(D, out);
  EXPECT_THAT(out, ElementsAre(A, D));
}

}  // namespace
}  // namespace rdv::common
