#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rdv/planner/cmdp.hpp"

namespace rdv::planner {

enum class LpStatus { kOptimal, kInfeasible, kUnbounded, kStopped, kError, kNotRun };
const char* to_string(LpStatus s);

struct LpSize {
  int rows = 0;
  int cols = 0;
  std::int64_t nonzeros = 0;
};

struct LpSolution {
  LpStatus status = LpStatus::kError;
  double objective = 0.0;
  std::vector<double> y;  ///< occupancy per column (4 s + a)
  int iterations = 0;
  double solve_s = 0.0;
};

/// How the risk constraint is written.
enum class LpForm {
  /// Paper eq. 16 literally: one dense row sum y(s,a) P_fail(s,a) <= delta.
  kPaper,
  /// The same constraint through one failure sink per UGV state g and one per epoch k:
  /// f_g = sum_{s in g, a} y(s,a) P_fail(s,a), h_k = sum_{g in k} f_g, sum_k h_k <= delta.
  /// Equivalent (the sinks are determined by y); it keeps every row short, which
  /// CoinFactorization needs: its singleton phase is quadratic in a row's length (docs/solver.md).
  kSparseRisk,
  /// kSparseRisk, and every rendezvous column sends its mass through hub rows instead of
  /// straight to its successors: y(s,a) scale(s,a) into the hub of (g, a), that hub into the hub
  /// of (next UGV state, return-leg kernel), which alone spreads it over the levels by the
  /// kernel. The hubs are determined by y, so the feasible set in y and the optimum are
  /// unchanged; a near-full level no longer has one entry per rendezvous column reaching it
  /// (up to 3 672 at 101 levels), which CoinFactorization's row singletons paid for
  /// quadratically, and the LP has 30 % fewer nonzeros (docs/solver.md).
  kHubs,
};
const char* to_string(LpForm f);

/// The occupancy-measure LP of the CMDP (paper eq. 15-18): one flow-conservation row per
/// built state, then the risk constraint. Held in COIN-OR CLP, loaded column-major in one call.
class CmdpLp {
 public:
  CmdpLp(const Cmdp& m, double delta, LpForm form = LpForm::kHubs);
  ~CmdpLp();
  CmdpLp(const CmdpLp&) = delete;
  CmdpLp& operator=(const CmdpLp&) = delete;

  LpSize size() const { return size_; }
  /// The nonzeros the LP of `m` will have, without building it.
  static std::int64_t nonzeros(const Cmdp& m, LpForm form = LpForm::kHubs);
  /// Rows, columns and nonzeros of the LP of `m`, without building it.
  static LpSize shape(const Cmdp& m, LpForm form = LpForm::kHubs);
  /// The largest LP CLP is given. Debian's CLP certified a 112 M-nonzero LP (isr_paper, 451
  /// floor levels, 28 s, 6.7 GB) and crashed (SIGSEGV in ClpPackedMatrix::fillBasis, warm
  /// primal) on 151 M and 195 M (526 and 601 levels); above this limit solve() certifies with
  /// the Lagrangian's dual bound instead. Counted in the kSparseRisk form, the LP those were.
  static constexpr std::int64_t kMaxNonzeros = 110'000'000;
  /// Moves the risk row's bound to delta (a sweep re-uses the LP).
  void set_delta(double delta);
  /// Seconds spent building the arrays and loading them into CLP.
  double load_s() const { return load_s_; }

  /// Primal simplex warm-started from the basis of a policy: `actions` basic in every state;
  /// then either the risk row's slack basic (extra_state < 0: the policy's risk must be
  /// <= delta), or the column (extra_state, extra_action) basic and the risk row at its bound
  /// (the Lagrangian's policy randomizing in one state, docs/solver.md).
  LpSolution solve_warm(const std::vector<std::uint8_t>& actions, int extra_state = -1, int extra_action = 0);
  /// Cold start (all-slack basis, primal simplex): slow on large models; kept to cross-check.
  LpSolution solve_cold();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LpSize size_;
  double load_s_ = 0.0;
};

}  // namespace rdv::planner
