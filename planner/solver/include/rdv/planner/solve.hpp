#pragma once

#include <cstdint>
#include <memory>

#include "rdv/planner/policy.hpp"

namespace rdv::planner {

enum class SolveMethod {
  kWarm,  ///< Lagrangian bisection, then CLP primal simplex warm-started from its basis
  kCold,  ///< CLP from an all-slack basis (cross-check)
};

struct SolveOptions {
  double delta = 0.1;
  Discretization disc;
  SolveMethod method = SolveMethod::kWarm;
  /// The model's start (cmdp.hpp): the mission's start by default; a later state for a replan.
  ModelStart start;
  /// Model-size guard (model_size.hpp): the solve stops with ModelTooLarge, before allocating
  /// the model, when its estimated peak memory exceeds this. 0: no guard.
  std::uint64_t max_memory_bytes = 0;
  /// Time guard (model_size.hpp, --max-time): the solve stops with SolveTooLong, before
  /// building the model, when its estimated time exceeds this many seconds. 0: no guard.
  double max_time_s = 0.0;
  /// Where the phases are reported (common/progress.hpp): the model, the Lagrangian's passes,
  /// CLP's certificate and the pricing rounds. Null: nowhere. The expected sizes it shows (the
  /// time estimate's states and passes; 0: unknown).
  common::Progress* progress = nullptr;
  double progress_states = 0.0;
  double progress_passes = 0.0;
  /// The largest warm-start basis CLP is given (CmdpLp::basis_size; default the size CLP can
  /// factorize, CmdpLp::kMaxBasisSize); above it the Lagrangian's dual bound certifies.
  std::int64_t max_clp_basis = CmdpLp::kMaxBasisSize;
};

enum class SolveStatus { kOptimal, kInfeasible, kLpFailed };
const char* to_string(SolveStatus s);

struct SolveResult {
  SolveStatus status = SolveStatus::kLpFailed;
  std::shared_ptr<const Cmdp> model;
  LagrangianResult lagrangian;
  LpStatus lp_status = LpStatus::kNotRun;  ///< kNotRun: CLP was not called (infeasible, or the LP too large)
  /// The solved policy; when infeasible, the min-risk policy (its info.risk is min_risk).
  std::shared_ptr<const Policy> policy;
};

/// One model solved for one delta or many (a sweep): the model, the LP (in CLP) and the
/// Lagrangian's best responses are built once, and each delta starts from what the earlier ones
/// found (docs/solver.md). solve(world, opt) is ModelSolver(world, opt).solve(opt.delta).
class ModelSolver {
 public:
  ModelSolver(std::shared_ptr<const common::World> world, const SolveOptions& opt);
  ~ModelSolver();
  ModelSolver(const ModelSolver&) = delete;
  ModelSolver& operator=(const ModelSolver&) = delete;

  const std::shared_ptr<const Cmdp>& model() const { return model_; }
  /// As solve(), for this delta (opt.delta is not used).
  SolveResult solve(double delta);

 private:
  SolveOptions opt_;
  std::shared_ptr<const Cmdp> model_;
  double build_s_ = 0.0;  ///< reported by the first solve
  std::unique_ptr<CmdpLp> lp_;
  LagrangianCache cache_;
};

/// scenario -> CMDP -> Lagrangian -> CLP -> policy, with timings in policy->info.timings.
/// A warm start whose basis is above opt.max_clp_basis (a cold start: an LP above
/// CmdpLp::kMaxNonzeros) is not given to CLP: the Lagrangian policy is returned, certified by
/// its dual bound (info.solver says so; status kLpFailed if the bound and the policy's value
/// differ by more than 1e-9 relative).
SolveResult solve(std::shared_ptr<const common::World> world, const SolveOptions& opt);

/// The Lagrangian optimum (docs/solver.md: a pure policy randomizing in at most one state) as a
/// policy, without CLP's certificate: for grid studies on models too large for the LP. Its
/// value is the LP optimum whenever CLP certifies it in 0 iterations (measured on isr_paper).
/// info.solver = "lagrangian"; status kInfeasible as solve() when delta < min risk.
SolveResult solve_lagrangian_only(std::shared_ptr<const common::World> world, const SolveOptions& opt);

}  // namespace rdv::planner
