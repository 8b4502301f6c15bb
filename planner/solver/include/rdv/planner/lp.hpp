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
  double solve_s = 0.0;   ///< CLP and the pricing, without load_s
  double load_s = 0.0;    ///< building and adding the columns this solve gave CLP (LpColumns::kPriced)
  /// LpColumns::kPriced: the pricing passes over the columns CLP did not hold (each after a CLP
  /// solve; more than one when a pass found columns to add), and the columns CLP holds at the end.
  int pricing_rounds = 0;
  double pricing_s = 0.0;  ///< of solve_s
  LpSize loaded;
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

/// Which occupancy columns CLP holds (the failure sinks and hubs it always holds).
enum class LpColumns {
  kAll,  ///< every column: the LP as it is (the cold start, the cross-checks)
  /// Those of the warm start's basis, and those the pricing adds: after each CLP solve every
  /// column CLP does not hold is priced with CLP's row duals (reduced cost c - a^T pi, to CLP's
  /// dual tolerance), and the ones below it are added and CLP solves again, until none is. The
  /// duals are then feasible for every column of the LP and CLP's optimum is the LP's
  /// (docs/solver.md, "Priced columns"). CLP's arrays scale with its columns: at 301 levels it
  /// holds a quarter of them.
  kPriced,
};

/// The occupancy-measure LP of the CMDP (paper eq. 15-18): one flow-conservation row per
/// built state, then the risk constraint. Held in COIN-OR CLP, loaded column-major in one call.
class CmdpLp {
 public:
  /// kPriced keeps a reference to `m`, which must outlive the LP. Its columns are loaded by the
  /// first solve_warm (none is held before).
  CmdpLp(const Cmdp& m, double delta, LpForm form = LpForm::kHubs, LpColumns columns = LpColumns::kAll);
  ~CmdpLp();
  CmdpLp(const CmdpLp&) = delete;
  CmdpLp& operator=(const CmdpLp&) = delete;

  /// The LP's shape (every column, whichever CLP holds).
  LpSize size() const { return size_; }
  /// The nonzeros the LP of `m` will have, without building it.
  static std::int64_t nonzeros(const Cmdp& m, LpForm form = LpForm::kHubs);
  /// Rows, columns and nonzeros of the LP of `m`, without building it.
  static LpSize shape(const Cmdp& m, LpForm form = LpForm::kHubs);
  /// The largest LP a cold start is given (every column held; counted in the kSparseRisk form).
  /// Debian's CLP certified a 112 M-nonzero LP (isr_paper, 451 floor levels) and crashed on
  /// 151 M and 195 M (526 and 601 levels), all in the sparse-risk form, whose warm-start bases
  /// count 39.4 M, 52.9 M and 68.7 M: the crashes were kMaxBasisSize's.
  static constexpr std::int64_t kMaxNonzeros = 110'000'000;
  /// The largest basis CLP factorizes: rows + the nonzeros of the basic columns (basis_size).
  /// Debian's CoinUtils computes an array's size in bytes in an int (CoinArrayWithLength::
  /// conditionalNew), and CLP's factorization asks for 2 (3 m + 3 e) + 20 000 doubles of U for
  /// m basic variables with e entries: above 2^31 bytes, m + e ≈ 44.7 M, the size wraps and
  /// ClpPackedMatrix::fillBasis writes past the array (SIGSEGV, seen at 526, 601 and 1001 floor
  /// levels). solve() certifies larger ones with the Lagrangian's dual bound instead.
  static constexpr std::int64_t kMaxBasisSize = 40'000'000;
  /// rows + the nonzeros of the columns basic in the warm start solve_warm(actions, extra_state,
  /// extra_action) sets up (the risk row's slack counts one when it is basic).
  std::int64_t basis_size(const std::vector<std::uint8_t>& actions, int extra_state = -1, int extra_action = 0) const;
  /// Where solve_warm reports its phases: "CLP certificate" (its size unknown) and each
  /// "pricing round", in states priced. Null: none.
  void set_progress(common::Progress* progress);
  /// Moves the risk row's bound to delta (a sweep re-uses the LP).
  void set_delta(double delta);
  /// Seconds spent building the arrays and loading them into CLP (kPriced: the rows only).
  double load_s() const { return load_s_; }
  /// The dual tolerance of the warm solve, also the pricing's: a column whose reduced cost is
  /// at least -kDualTolerance leaves CLP's optimum optimal.
  static constexpr double kDualTolerance = 1e-6;
  /// The reduced cost of every occupancy column (4 s + a) under CLP's row duals of the last
  /// solve, held or not, as the pricing computes it.
  std::vector<double> reduced_costs() const;

  /// Primal simplex warm-started from the basis of a policy: `actions` basic in every state;
  /// then either the risk row's slack basic (extra_state < 0: the policy's risk must be
  /// <= delta), or the column (extra_state, extra_action) basic and the risk row at its bound
  /// (the Lagrangian's policy randomizing in one state, docs/solver.md). With kPriced, the
  /// basis's columns are added when CLP does not hold them yet, and the pricing runs after CLP.
  LpSolution solve_warm(const std::vector<std::uint8_t>& actions, int extra_state = -1, int extra_action = 0);
  /// Cold start (all-slack basis, primal simplex): slow on large models; kept to cross-check.
  /// kAll only (InputError otherwise).
  LpSolution solve_cold();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LpSize size_;
  double load_s_ = 0.0;
};

}  // namespace rdv::planner
