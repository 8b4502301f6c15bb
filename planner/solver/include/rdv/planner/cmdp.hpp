#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "rdv/common/action.hpp"
#include "rdv/common/energy_model.hpp"
#include "rdv/common/progress.hpp"
#include "rdv/common/world.hpp"
#include "rdv/planner/known_changes.hpp"

namespace rdv::planner {

/// The four actions (rdv/common/action.hpp), in this order everywhere (docs/solver.md).
using common::Action;
using common::is_best_range;
using common::is_rendezvous;
using common::kNumActions;
using common::to_string;

/// How the continuous state is discretized.
struct Discretization {
  int battery_levels = 101;
  double ugv_resolution_m = 1.0;
  common::UgvPositionModel ugv_model = common::UgvPositionModel::kExact;
  common::BatteryRounding rounding = common::BatteryRounding::kCell;
};
Discretization discretization_of(const common::Scenario& s);

/// Energy of battery level `b`, and the conservative (floored) level of an energy.
struct BatteryGrid {
  int levels = 2;
  double capacity_j = 1.0;
  double step_j() const { return capacity_j / (levels - 1); }
  double energy_of(int b) const { return b * step_j(); }
  /// floor(e (B-1) / E), clamped to [0, B-1]; energies below 0 map to 0.
  int level_of(double energy_j) const;
};

/// Deterministic part of an action taken at a (k, g) pair.
struct UgvStep {
  double duration_s = 0.0;  ///< flight + wait + recharge + return flight
  int next_g = -1;          ///< UGV-state index at k+1 (-1 when k+1 ends the tour)
  double first_leg_m = 0.0;   ///< forward: the leg; rendezvous: a -> p
  double second_leg_m = 0.0;  ///< rendezvous: p -> a' (0 for a forward action)
  int rendezvous_node = -1;
  double meet_after_s = 0.0;
};

/// A UGV state in the model at decision epoch k.
struct ModelUgvState {
  int k = 0;
  common::UgvState ugv;
};

/// The drop distribution of one leg at one speed: shift-invariant in the battery level, so one
/// kernel serves every column that flies that leg (docs/solver.md). From level `from`, the
/// successor level from - d_min - i has probability p[i] (level 0, for interpolated levels,
/// level0[from]).
struct LegKernel {
  int d_min = 0;
  std::vector<double> p;
  std::vector<double> level0;  ///< interpolate only: P(level 0 | start from), per start level
  double p_min = 0.0;          ///< the smallest p[i]
};

/// One successor of a column.
struct Successor {
  std::int32_t state;
  double prob;
};

/// The reachable CMDP: states (k, g, b) are numbered in order of k (a topological order:
/// every successor of a state has a larger index); column (s, a) is 4 s + a.
/// Failure and tour-complete are sinks, not states: the mass of column c that goes to
/// tour-complete is 1 - p_fail[c] - sum of its successor probabilities.
/// Transitions are not stored one by one: a column names its leg's kernel, a scale (the
/// probability that a rendezvous's first leg succeeds) and the UGV state it leads to.
class Cmdp {
 public:
  /// Probabilities below this are folded into a conservative neighbour (more energy spent, or
  /// failure) so that the LP holds no entries CLP would drop as numerically zero.
  static constexpr double kMinProb = 1e-12;

  std::shared_ptr<const common::World> world;
  Discretization disc;
  BatteryGrid battery;
  int legs = 0;

  std::vector<ModelUgvState> ugv;              ///< the UGV-state table, ordered by k
  std::vector<std::array<UgvStep, kNumActions>> ugv_steps;  ///< per g
  std::vector<int> layer_g_begin;              ///< g indices of epoch k: [layer_g_begin[k], layer_g_begin[k+1])

  std::vector<std::int32_t> state_g;
  std::vector<std::int32_t> state_b;
  std::vector<std::int32_t> layer_state_begin;  ///< states of epoch k

  std::vector<double> cost;    ///< per column [s]
  std::vector<double> p_fail;  ///< per column
  std::vector<LegKernel> kernels;
  std::vector<std::int32_t> col_kernel;  ///< per column; -1: no successor
  std::vector<double> col_scale;         ///< per column: P(first leg succeeds) for a rendezvous, else 1

  int state_count() const { return static_cast<int>(state_g.size()); }
  std::int64_t column_count() const { return static_cast<std::int64_t>(cost.size()); }
  std::int64_t transition_count() const { return transitions_; }
  /// -1 when (g, b) was not built.
  int state_index(int g, int b) const { return g_level_state_[static_cast<std::size_t>(g) * battery.levels + b]; }
  int initial_state() const { return 0; }
  /// Where the Lagrangian's search for the multiplier starts (ModelStart::lambda_hint; 0: none).
  double lambda_hint = 0.0;

  /// Calls f(successor state, probability) for every successor of column c, in order of
  /// decreasing battery level (increasing state index within the next UGV state's levels).
  template <class F>
  void for_each_successor(std::int64_t c, F&& f) const {
    const auto cu = static_cast<std::size_t>(c);
    const int kid = col_kernel[cu];
    if (kid < 0) return;
    const auto s = cu / kNumActions;
    const int a = static_cast<int>(cu % kNumActions);
    const int next_g = ugv_steps[static_cast<std::size_t>(state_g[s])][static_cast<std::size_t>(a)].next_g;
    const int from = is_rendezvous(static_cast<Action>(a)) ? battery.levels - 1 : state_b[s];
    for_each_kernel_successor(kid, from, next_g, col_scale[cu], f);
  }
  /// Calls f(state, scale * probability) for kernel `kid` flown from level `from` into the
  /// levels of UGV state `next_g`, skipping (as the build folded them) probabilities below
  /// kMinProb; the order is that of for_each_successor.
  template <class F>
  void for_each_kernel_successor(int kid, int from, int next_g, double scale, F&& f) const {
    const LegKernel& k = kernels[static_cast<std::size_t>(kid)];
    const int j0 = from - k.d_min;
    const int n = std::min(static_cast<int>(k.p.size()), j0 + 1);
    const std::int32_t* row = g_level_state_.data() + static_cast<std::size_t>(next_g) * battery.levels;
    if (k.level0.empty() && scale * k.p_min >= kMinProb) {  // nothing to skip: the same terms, no tests
      for (int i = 0; i < n; ++i) f(row[j0 - i], scale * k.p[static_cast<std::size_t>(i)]);
      return;
    }
    for (int i = 0; i < n; ++i) {
      const int j = j0 - i;
      const double pj = scale * ((j == 0 && !k.level0.empty()) ? k.level0[static_cast<std::size_t>(from)]
                                                                : k.p[static_cast<std::size_t>(i)]);
      if (pj < kMinProb) continue;  // folded into p_fail when the model was built
      f(row[j], pj);
    }
  }
  /// The successors of column c (for tests and tools; the solver iterates for_each_successor).
  std::vector<Successor> successors(std::int64_t c) const {
    std::vector<Successor> out;
    for_each_successor(c, [&](std::int32_t s, double p) { out.push_back({s, p}); });
    return out;
  }

  std::vector<std::int32_t> g_level_state_;  ///< dense (g, b) -> state index, -1 when not built
  std::int64_t transitions_ = 0;
};

/// Runs f(s_begin, s_end) over the states of each epoch of `m`, last epoch first, on both
/// cores: an epoch's states depend only on the next epoch's (the model is acyclic and layered),
/// so a backward pass may split each epoch in two halves.
template <class F>
void backward_layers(const Cmdp& m, F&& f) {
  constexpr int kMinHalf = 4096;  // below this a second thread costs more than it saves
  for (int k = m.legs - 1; k >= 0; --k) {
    const int b = m.layer_state_begin[static_cast<std::size_t>(k)];
    const int e = m.layer_state_begin[static_cast<std::size_t>(k) + 1];
    if (e - b < 2 * kMinHalf) {
      f(b, e);
      continue;
    }
    const int mid = b + (e - b) / 2;
    std::thread other([&] { f(mid, e); });
    f(b, mid);
    other.join();
  }
}

/// Where the model starts: by default the mission's start, (k = 0, the UGV's start, a full
/// battery). A later start gives the model of the rest of the tour from that state, for
/// replanning (docs/solver.md, "Replanning"): its epochs before k are empty, its state 0 is
/// the start, and from there it equals the sub-model of the full model reachable from that state.
struct ModelStart {
  int k = 0;
  std::optional<common::UgvState> ugv;  ///< empty: the UGV's start (world.ugv_start())
  int battery_level = -1;               ///< -1: full (B - 1)
  /// The power distributions at best-endurance and best-range speed, when already computed for
  /// this scenario (replanning reuses them; each is a quadrature of about 0.05 s); null: computed.
  std::shared_ptr<const std::array<common::PowerDistribution, 2>> power;
  KnownChanges known;  ///< the changes the model is built with (none by default)
  /// The multiplier of the policy being replanned, where the Lagrangian's search starts
  /// (lagrangian.hpp; 0: the search starts from lambda = 0). An on-model replan's budget is the
  /// old policy's risk-to-go, for which that multiplier is optimal: the search then takes two
  /// passes. It changes where the search starts, not the optimum it certifies.
  double lambda_hint = 0.0;
  /// The number of states the model is expected to have (0: unknown): its per-state and
  /// per-column arrays are reserved for that many up front, instead of growing (and being
  /// copied) epoch by epoch. Only memory: the model does not depend on it.
  std::int64_t expected_states = 0;
};

/// Builds the states reachable from the start (default s0 = (0, g0, B-1)) under any action.
/// `progress`: the phase "model", in states expanded, of `progress_states` (0: unknown; the
/// size estimate's, model_size.hpp).
Cmdp build_cmdp(std::shared_ptr<const common::World> world, const Discretization& disc, const ModelStart& start = {},
                common::Progress* progress = nullptr, double progress_states = 0.0);

}  // namespace rdv::planner
