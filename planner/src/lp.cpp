#include "rdv/planner/lp.hpp"

#include <chrono>
#include <limits>

#include <coin/ClpSimplex.hpp>

#include "rdv/common/error.hpp"

namespace rdv::planner {

const char* to_string(LpStatus s) {
  switch (s) {
    case LpStatus::kOptimal: return "optimal";
    case LpStatus::kInfeasible: return "infeasible";
    case LpStatus::kUnbounded: return "unbounded";
    case LpStatus::kStopped: return "stopped";
    case LpStatus::kError: return "error";
  }
  return "?";
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

struct CmdpLp::Impl {
  ClpSimplex model;
  int states = 0;
  int cols = 0;

  LpSolution finish(std::chrono::steady_clock::time_point t0) {
    LpSolution out;
    out.solve_s = seconds_since(t0);
    out.iterations = model.numberIterations();
    switch (model.status()) {
      case 0: out.status = LpStatus::kOptimal; break;
      case 1: out.status = LpStatus::kInfeasible; break;
      case 2: out.status = LpStatus::kUnbounded; break;
      case 3: out.status = LpStatus::kStopped; break;
      default: out.status = LpStatus::kError; break;
    }
    out.objective = model.objectiveValue();
    const double* y = model.primalColumnSolution();
    out.y.assign(y, y + cols);
    return out;
  }
};

CmdpLp::CmdpLp(const Cmdp& m, double delta) : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = m.state_count();
  const auto ncols = m.column_count();
  if (ncols > std::numeric_limits<int>::max() / 2) throw InputError("LP too large for CLP");
  const int risk_row = n;
  std::vector<CoinBigIndex> start(static_cast<std::size_t>(ncols) + 1);
  const std::int64_t nnz_max = ncols * 2 + m.transition_count();
  if (nnz_max > std::numeric_limits<CoinBigIndex>::max()) throw InputError("LP has too many nonzeros for CLP");
  std::vector<int> index;
  std::vector<double> value;
  index.reserve(static_cast<std::size_t>(nnz_max));
  value.reserve(static_cast<std::size_t>(nnz_max));
  for (std::int64_t c = 0; c < ncols; ++c) {
    start[static_cast<std::size_t>(c)] = static_cast<CoinBigIndex>(index.size());
    index.push_back(static_cast<int>(c / kNumActions));
    value.push_back(1.0);
    for (auto i = m.succ_begin[static_cast<std::size_t>(c)]; i < m.succ_begin[static_cast<std::size_t>(c) + 1]; ++i) {
      index.push_back(m.succ_state[static_cast<std::size_t>(i)]);
      value.push_back(-m.succ_prob[static_cast<std::size_t>(i)]);
    }
    if (m.p_fail[static_cast<std::size_t>(c)] > 0.0) {
      index.push_back(risk_row);
      value.push_back(m.p_fail[static_cast<std::size_t>(c)]);
    }
  }
  start.back() = static_cast<CoinBigIndex>(index.size());
  std::vector<double> collb(static_cast<std::size_t>(ncols), 0.0);
  std::vector<double> colub(static_cast<std::size_t>(ncols), COIN_DBL_MAX);
  std::vector<double> rowlb(static_cast<std::size_t>(n) + 1, 0.0);
  std::vector<double> rowub(static_cast<std::size_t>(n) + 1, 0.0);
  rowlb[static_cast<std::size_t>(m.initial_state())] = rowub[static_cast<std::size_t>(m.initial_state())] = 1.0;
  rowlb[static_cast<std::size_t>(risk_row)] = -COIN_DBL_MAX;
  rowub[static_cast<std::size_t>(risk_row)] = delta;
  auto& model = impl_->model;
  model.setLogLevel(0);
  model.loadProblem(static_cast<int>(ncols), n + 1, start.data(), index.data(), value.data(), collb.data(),
                    colub.data(), m.cost.data(), rowlb.data(), rowub.data());
  impl_->states = n;
  impl_->cols = static_cast<int>(ncols);
  size_ = {n + 1, static_cast<int>(ncols), static_cast<std::int64_t>(index.size())};
  load_s_ = seconds_since(t0);
}

CmdpLp::~CmdpLp() = default;

LpSolution CmdpLp::solve_warm(const std::vector<std::uint8_t>& feasible_actions) {
  const auto t0 = std::chrono::steady_clock::now();
  auto& model = impl_->model;
  if (static_cast<int>(feasible_actions.size()) != impl_->states) throw InputError("warm start: wrong policy size");
  model.createStatus();
  for (int c = 0; c < impl_->cols; ++c) model.setColumnStatus(c, ClpSimplex::atLowerBound);
  for (int s = 0; s < impl_->states; ++s) {
    model.setColumnStatus(s * kNumActions + feasible_actions[static_cast<std::size_t>(s)], ClpSimplex::basic);
    model.setRowStatus(s, ClpSimplex::atLowerBound);
  }
  model.setRowStatus(impl_->states, ClpSimplex::basic);
  std::fill_n(model.primalColumnSolution(), impl_->cols, 0.0);
  model.primal(0, 0);
  return impl_->finish(t0);
}

LpSolution CmdpLp::solve_cold() {
  const auto t0 = std::chrono::steady_clock::now();
  impl_->model.allSlackBasis(true);
  impl_->model.primal();
  return impl_->finish(t0);
}

}  // namespace rdv::planner
