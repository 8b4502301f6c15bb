#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rdv/planner/cmdp.hpp"

namespace rdv::planner {

enum class LpStatus { kOptimal, kInfeasible, kUnbounded, kStopped, kError };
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

/// The occupancy-measure LP of the CMDP (paper eq. 15-18): one flow-conservation row per
/// built state, then the risk row. Held in COIN-OR CLP, loaded column-major in one call.
class CmdpLp {
 public:
  CmdpLp(const Cmdp& m, double delta);
  ~CmdpLp();
  CmdpLp(const CmdpLp&) = delete;
  CmdpLp& operator=(const CmdpLp&) = delete;

  LpSize size() const { return size_; }
  /// Seconds spent building the arrays and loading them into CLP.
  double load_s() const { return load_s_; }

  /// Primal simplex warm-started from the basis of a deterministic policy whose risk is
  /// <= delta: its action column basic in every state, the risk row's slack basic.
  LpSolution solve_warm(const std::vector<std::uint8_t>& feasible_actions);
  /// Cold start (all-slack basis, primal simplex): slow on large models; kept to cross-check.
  LpSolution solve_cold();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LpSize size_;
  double load_s_ = 0.0;
};

}  // namespace rdv::planner
