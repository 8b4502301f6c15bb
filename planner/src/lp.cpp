#include "rdv/planner/lp.hpp"

#include <chrono>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>

#include "rdv/common/error.hpp"

namespace rdv::planner {

const char* to_string(LpStatus s) {
  switch (s) {
    case LpStatus::kOptimal: return "optimal";
    case LpStatus::kInfeasible: return "infeasible";
    case LpStatus::kUnbounded: return "unbounded";
    case LpStatus::kStopped: return "stopped";
    case LpStatus::kError: return "error";
    case LpStatus::kNotRun: return "not_run";
  }
  return "?";
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

const char* to_string(LpForm f) {
  switch (f) {
    case LpForm::kPaper: return "paper";
    case LpForm::kSparseRisk: return "sparse-risk";
    case LpForm::kHubs: return "hubs";
  }
  return "?";
}

namespace {
/// Failure sinks of the sparse forms: one per UGV state, then one per epoch (docs/solver.md).
int sink_count(const Cmdp& m, LpForm form) {
  return form == LpForm::kPaper ? 0 : static_cast<int>(m.ugv.size()) + m.legs;
}

/// The rendezvous hubs of LpForm::kHubs: a rendezvous column (s, a) goes through the hub of
/// (g(s), a), which goes through the hub of (next UGV state, return-leg kernel), whose column
/// spreads the mass over the levels. A column whose kernel entries would be folded at its
/// scale (below Cmdp::kMinProb) keeps its own successors: a hub's spread does not depend on it.
struct Hubs {
  std::vector<std::int32_t> col;   ///< per state and rendezvous action (2 s + a - 2): level-1 hub, or -1
  std::vector<std::int32_t> up;    ///< per level-1 hub: its level-2 hub
  std::vector<std::int32_t> kid;   ///< per level-2 hub: the kernel
  std::vector<std::int32_t> next_g;  ///< per level-2 hub: the UGV state it leads to
  std::vector<std::int32_t> width;   ///< per level-2 hub: its successor count
  std::int64_t nonzeros_saved = 0;   ///< successor entries of the routed columns, less their hub entry

  int level1() const { return static_cast<int>(up.size()); }
  int count() const { return static_cast<int>(up.size() + kid.size()); }
  std::int64_t own_nonzeros() const {  // hub columns: +1 and -1 (level 1), +1 and the spread (level 2)
    std::int64_t nnz = 2 * static_cast<std::int64_t>(up.size());
    for (const int w : width) nnz += 1 + w;
    return nnz;
  }
  int hub_of(std::int64_t c) const {
    const int a = static_cast<int>(c % kNumActions);
    if (col.empty() || !is_rendezvous(static_cast<Action>(a))) return -1;
    return col[static_cast<std::size_t>(c / kNumActions * 2 + (a - 2))];
  }
};

Hubs plan_hubs(const Cmdp& m, LpForm form) {
  Hubs h;
  if (form != LpForm::kHubs) return h;
  const int full = m.battery.levels - 1;
  const auto n = static_cast<std::size_t>(m.state_count());
  h.col.assign(2 * n, -1);
  std::vector<double> min_p(m.kernels.size(), -1.0);  // per kernel from the full level; -1: not yet
  std::vector<int> spread(m.kernels.size(), 0);
  std::vector<std::int32_t> level1(2 * m.ugv.size(), -1);  // per (g, rendezvous action)
  std::unordered_map<std::int64_t, std::int32_t> level2;   // (next_g, kernel) -> hub
  for (std::size_t s = 0; s < n; ++s) {
    const auto g = static_cast<std::size_t>(m.state_g[s]);
    for (int a = 2; a < kNumActions; ++a) {
      const std::size_t c = s * kNumActions + static_cast<std::size_t>(a);
      const int kid = m.col_kernel[c];
      if (kid < 0) continue;
      const int next_g = m.ugv_steps[g][static_cast<std::size_t>(a)].next_g;
      auto& mp = min_p[static_cast<std::size_t>(kid)];
      if (mp < 0.0) {
        mp = 1.0;
        m.for_each_kernel_successor(kid, full, next_g, 1.0, [&](std::int32_t, double p) {
          mp = std::min(mp, p);
          ++spread[static_cast<std::size_t>(kid)];
        });
      }
      if (m.col_scale[c] * mp < Cmdp::kMinProb) continue;  // some entry folded at this scale
      const std::int64_t key = static_cast<std::int64_t>(next_g) * static_cast<std::int64_t>(m.kernels.size()) + kid;
      auto [it, fresh] = level2.try_emplace(key, static_cast<std::int32_t>(h.kid.size()));
      if (fresh) {
        h.kid.push_back(kid);
        h.next_g.push_back(next_g);
        h.width.push_back(spread[static_cast<std::size_t>(kid)]);
      }
      auto& h1 = level1[g * 2 + static_cast<std::size_t>(a - 2)];
      if (h1 < 0) {
        h1 = static_cast<std::int32_t>(h.up.size());
        h.up.push_back(it->second);
      }
      if (h.up[static_cast<std::size_t>(h1)] != it->second) continue;  // (g, a) has one kernel; never taken
      h.col[s * 2 + static_cast<std::size_t>(a - 2)] = h1;
      h.nonzeros_saved += spread[static_cast<std::size_t>(kid)] - 1;
    }
  }
  return h;
}

std::int64_t count_nonzeros(const Cmdp& m, LpForm form, const Hubs& h) {
  std::int64_t nnz = m.column_count() + m.transition_count();  // own row + successors
  for (const double p : m.p_fail) nnz += p > 0.0;               // its sink (or the risk row)
  return nnz + 2 * static_cast<std::int64_t>(sink_count(m, form)) + h.own_nonzeros() - h.nonzeros_saved;
}
}  // namespace

struct CmdpLp::Impl {
  ClpSimplex model;
  LpForm form = LpForm::kSparseRisk;
  int states = 0;
  int y_cols = 0;      ///< occupancy columns 4 n
  int sinks = 0;       ///< failure-sink columns/rows (sparse forms)
  int hubs = 0;        ///< rendezvous-hub columns/rows (kHubs), after the sinks
  int risk_row = 0;    ///< the row bounded by delta
  bool solved = false;  ///< a warm solve has run: its work areas are kept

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
    out.y.assign(y, y + y_cols);
    return out;
  }
};

std::int64_t CmdpLp::nonzeros(const Cmdp& m, LpForm form) { return count_nonzeros(m, form, plan_hubs(m, form)); }

LpSize CmdpLp::shape(const Cmdp& m, LpForm form) {
  const int sinks = sink_count(m, form);
  const Hubs h = plan_hubs(m, form);
  return {m.state_count() + sinks + h.count() + 1, static_cast<int>(m.column_count()) + sinks + h.count(),
          count_nonzeros(m, form, h)};
}

CmdpLp::CmdpLp(const Cmdp& m, double delta, LpForm form) : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = m.state_count();
  const auto ny = m.column_count();
  const bool sparse = form != LpForm::kPaper;
  const int sinks = sink_count(m, form);
  const Hubs hubs = plan_hubs(m, form);
  const int nhubs = hubs.count();
  const int hub_row = n + sinks;  // level-1 hubs, then level-2 hubs
  const int ugv_sinks = sparse ? static_cast<int>(m.ugv.size()) : 0;  // then one per epoch
  if (ny + sinks + nhubs > std::numeric_limits<int>::max() / 2) throw InputError("LP too large for CLP");
  const std::int64_t nnz = count_nonzeros(m, form, hubs);
  if (nnz > std::numeric_limits<CoinBigIndex>::max()) throw InputError("LP has too many nonzeros for CLP");
  const int rows = n + sinks + nhubs + 1;
  const int risk_row = rows - 1;
  const auto ncols = static_cast<std::size_t>(ny) + static_cast<std::size_t>(sinks) + static_cast<std::size_t>(nhubs);
  // The column-major arrays are written once, in the exact size, and handed to CLP, which
  // takes them over (CoinPackedMatrix::assignMatrix): no copy of the matrix is ever made.
  std::unique_ptr<CoinBigIndex[]> start_own(new CoinBigIndex[ncols + 1]);
  std::unique_ptr<int[]> index_own(new int[static_cast<std::size_t>(nnz)]);
  std::unique_ptr<double[]> value_own(new double[static_cast<std::size_t>(nnz)]);
  CoinBigIndex* start = start_own.get();
  int* index = index_own.get();
  double* value = value_own.get();
  CoinBigIndex pos = 0;
  for (std::int64_t c = 0; c < ny; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    start[cu] = pos;
    const int s = static_cast<int>(c / kNumActions);
    index[pos] = s;
    value[pos++] = 1.0;
    if (const int h = hubs.hub_of(c); h >= 0) {
      index[pos] = hub_row + h;
      value[pos++] = -m.col_scale[cu];
    } else {
      m.for_each_successor(c, [&](std::int32_t s2, double p) {
        index[pos] = s2;
        value[pos++] = -p;
      });
    }
    if (m.p_fail[cu] > 0.0) {
      index[pos] = sparse ? n + m.state_g[static_cast<std::size_t>(s)] : risk_row;
      value[pos++] = m.p_fail[cu];
    }
  }
  // f_g: -1 in its sink row, +1 in its epoch's row; h_k: -1 in the epoch's row, +1 in the risk
  // row. Two levels keep every row short, also the risk row (docs/solver.md).
  for (int i = 0; i < sinks; ++i) {
    start[static_cast<std::size_t>(ny) + static_cast<std::size_t>(i)] = pos;
    index[pos] = n + i;
    value[pos++] = -1.0;
    index[pos] = i < ugv_sinks ? n + ugv_sinks + m.ugv[static_cast<std::size_t>(i)].k : risk_row;
    value[pos++] = 1.0;
  }
  // Hubs: level 1 passes its mass to its level-2 hub, which spreads it by the kernel from the
  // full level (the scale was applied by the rendezvous column).
  const int full = m.battery.levels - 1;
  for (int h = 0; h < nhubs; ++h) {
    start[static_cast<std::size_t>(ny) + static_cast<std::size_t>(sinks) + static_cast<std::size_t>(h)] = pos;
    index[pos] = hub_row + h;
    value[pos++] = 1.0;
    if (h < hubs.level1()) {
      index[pos] = hub_row + hubs.level1() + hubs.up[static_cast<std::size_t>(h)];
      value[pos++] = -1.0;
    } else {
      const auto h2 = static_cast<std::size_t>(h - hubs.level1());
      m.for_each_kernel_successor(hubs.kid[h2], full, hubs.next_g[h2], 1.0, [&](std::int32_t s2, double p) {
        index[pos] = s2;
        value[pos++] = -p;
      });
    }
  }
  start[ncols] = pos;
  if (pos != nnz) throw std::logic_error("CmdpLp: nonzero count mismatch");
  auto& model = impl_->model;
  model.setLogLevel(std::getenv("RDV_CLP_LOG") ? std::atoi(std::getenv("RDV_CLP_LOG")) : 0);
  // CLP's own arrays in their default state (columns in [0, inf), rows free, costs 0), written
  // in place: no bound or cost array of ours, no empty matrix, nothing copied.
  model.resize(rows, static_cast<int>(ncols));
  std::copy(m.cost.begin(), m.cost.end(), model.objective());
  double* rowlb = model.rowLower();
  double* rowub = model.rowUpper();
  std::fill_n(rowlb, rows, 0.0);
  std::fill_n(rowub, rows, 0.0);
  rowlb[m.initial_state()] = rowub[m.initial_state()] = 1.0;
  rowlb[risk_row] = -COIN_DBL_MAX;
  rowub[risk_row] = delta;
  auto matrix = std::make_unique<CoinPackedMatrix>();
  int* length = nullptr;
  start = start_own.release();
  index = index_own.release();
  value = value_own.release();
  matrix->assignMatrix(true, rows, static_cast<int>(ncols), nnz, value, index, start, length);
  model.replaceMatrix(matrix.release(), true);
  impl_->form = form;
  impl_->states = n;
  impl_->y_cols = static_cast<int>(ny);
  impl_->sinks = sinks;
  impl_->hubs = nhubs;
  impl_->risk_row = risk_row;
  size_ = {rows, static_cast<int>(ncols), nnz};
  load_s_ = seconds_since(t0);
}

CmdpLp::~CmdpLp() = default;

void CmdpLp::set_delta(double delta) { impl_->model.setRowUpper(impl_->risk_row, delta); }

LpSolution CmdpLp::solve_warm(const std::vector<std::uint8_t>& actions, int extra_state, int extra_action) {
  const auto t0 = std::chrono::steady_clock::now();
  auto& model = impl_->model;
  if (static_cast<int>(actions.size()) != impl_->states) throw InputError("warm start: wrong policy size");
  model.createStatus();
  const int ncols = impl_->y_cols + impl_->sinks + impl_->hubs;
  for (int c = 0; c < impl_->y_cols; ++c) model.setColumnStatus(c, ClpSimplex::atLowerBound);
  for (int g = 0; g < impl_->sinks + impl_->hubs; ++g) {  // sinks and hubs are determined by y: always basic
    model.setColumnStatus(impl_->y_cols + g, ClpSimplex::basic);
    model.setRowStatus(impl_->states + g, ClpSimplex::atLowerBound);
  }
  for (int s = 0; s < impl_->states; ++s) {
    model.setColumnStatus(s * kNumActions + actions[static_cast<std::size_t>(s)], ClpSimplex::basic);
    model.setRowStatus(s, ClpSimplex::atLowerBound);
  }
  if (extra_state >= 0) {
    model.setColumnStatus(extra_state * kNumActions + extra_action, ClpSimplex::basic);
    model.setRowStatus(impl_->risk_row, ClpSimplex::atUpperBound);
  } else {
    model.setRowStatus(impl_->risk_row, ClpSimplex::basic);
  }
  std::fill_n(model.primalColumnSolution(), ncols, 0.0);
  // The start is the exact optimum, CLP certifies it. Ties between actions at lambda* leave
  // rounding-level reduced costs (a few 1e-7 s measured), which CLP's default dual tolerance of
  // 1e-7 would "repair" by degenerate pivots costing seconds; 1e-6 s on costs of thousands of
  // seconds bounds the objective's error far below 1e-9 relative.
  model.setPrimalTolerance(1e-7);
  model.setDualTolerance(1e-6);
  // Unscaled: the matrix is already well scaled (probabilities, unit diagonal), and scaling
  // 9 M nonzeros costs 0.2 s of a certificate that needs no pivot.
  model.scaling(0);
  // The matrix is built without duplicates or tiny entries (128: skip CLP's checks), and a
  // certificate without pivots has no use for a row copy (256: none is made, 9 M nonzeros less).
  model.setSpecialOptions(model.specialOptions() | 128 | 256);
  // Keep CLP's work areas and factorization (1) for the next delta of a sweep, which then skips
  // what it can of their initialization (4): 50 delta at 26 levels 7 s of CPU instead of 31 s.
  model.primal(0, impl_->solved ? 1 | 4 : 1);
  impl_->solved = true;
  return impl_->finish(t0);
}

LpSolution CmdpLp::solve_cold() {
  const auto t0 = std::chrono::steady_clock::now();
  // From scratch the simplex accumulates error over ~1e4 pivots: tighter tolerances keep its
  // objective within 1e-6 (relative) of the exact one (tests/unit/planner/test_solver.cpp).
  impl_->model.setPrimalTolerance(1e-9);
  impl_->model.setDualTolerance(1e-9);
  impl_->model.allSlackBasis(true);
  // Unscaled: the matrix is already well scaled (probabilities, unit diagonal), and with CLP's
  // scaling the primal simplex stopped at a non-optimal vertex on toy (1.3 % above the optimum).
  impl_->model.scaling(0);
  impl_->model.primal();
  return impl_->finish(t0);
}

}  // namespace rdv::planner
