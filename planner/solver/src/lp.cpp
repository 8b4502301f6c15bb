#include "rdv/planner/lp.hpp"

#include <chrono>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <thread>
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
  const Cmdp* m = nullptr;
  ClpSimplex model;
  LpForm form = LpForm::kSparseRisk;
  LpColumns columns = LpColumns::kAll;
  Hubs hubs;
  int states = 0;
  int y_cols = 0;      ///< occupancy columns 4 n
  int sinks = 0;       ///< failure-sink columns/rows (sparse forms)
  int ugv_sinks = 0;   ///< of which one per UGV state, then one per epoch
  int nhubs = 0;       ///< rendezvous-hub columns/rows (kHubs), after the sinks
  int hub_row = 0;     ///< the first hub row
  int risk_row = 0;    ///< the row bounded by delta
  int rows = 0;
  /// CLP's column of each occupancy column, -1 when it holds none (kPriced; kAll: the identity).
  std::vector<std::int32_t> lp_col;
  /// Per CLP column: its occupancy column, or -1 for a sink or hub (kPriced).
  std::vector<std::int64_t> y_of;
  std::int64_t loaded_nonzeros = 0;
  double delta_before_load = 0.0;  ///< kPriced: the risk row's bound until the rows are loaded
  bool solved = false;  ///< a warm solve has run and CLP's columns have not changed since
  common::Progress* progress = nullptr;  ///< set_progress

  int col_of(std::int64_t c) const {
    return columns == LpColumns::kAll ? static_cast<int>(c) : lp_col[static_cast<std::size_t>(c)];
  }
  /// CLP's column of sink i; hub h is sink_col(sinks + h).
  int sink_col(int i) const { return (columns == LpColumns::kAll ? y_cols : 0) + i; }

  /// Calls f(row, value) for every entry of occupancy column c: +1 in its state's row, its
  /// successors' -P (or -scale in its hub's row), P_fail in its failure sink (or the risk row).
  template <class F>
  void for_each_entry(std::int64_t c, F&& f) const {
    const auto cu = static_cast<std::size_t>(c);
    const int s = static_cast<int>(c / kNumActions);
    f(s, 1.0);
    if (const int h = hubs.hub_of(c); h >= 0) {
      f(hub_row + h, -m->col_scale[cu]);
    } else {
      m->for_each_successor(c, [&](std::int32_t s2, double p) { f(s2, -p); });
    }
    if (m->p_fail[cu] > 0.0) f(form != LpForm::kPaper ? states + m->state_g[static_cast<std::size_t>(s)] : risk_row, m->p_fail[cu]);
  }
  /// The same for sink i: f_g -1 in its sink row, +1 in its epoch's row; h_k -1 in the epoch's
  /// row, +1 in the risk row. Two levels keep every row short, also the risk row (docs/solver.md).
  template <class F>
  void for_each_sink_entry(int i, F&& f) const {
    f(states + i, -1.0);
    f(i < ugv_sinks ? states + ugv_sinks + m->ugv[static_cast<std::size_t>(i)].k : risk_row, 1.0);
  }
  /// The same for hub h: level 1 passes its mass to its level-2 hub, which spreads it by the
  /// kernel from the full level (the scale was applied by the rendezvous column).
  template <class F>
  void for_each_hub_entry(int h, F&& f) const {
    f(hub_row + h, 1.0);
    if (h < hubs.level1()) {
      f(hub_row + hubs.level1() + hubs.up[static_cast<std::size_t>(h)], -1.0);
    } else {
      const auto h2 = static_cast<std::size_t>(h - hubs.level1());
      m->for_each_kernel_successor(hubs.kid[h2], m->battery.levels - 1, hubs.next_g[h2], 1.0,
                                   [&](std::int32_t s2, double p) { f(s2, -p); });
    }
  }

  /// Column-major arrays of the occupancy columns `ys` (null: all of them, in order), then
  /// (with_rim) the sinks and hubs (kAll) or the sinks and hubs first (kPriced), written once
  /// in their exact size (`nnz`, or counted here when negative).
  struct Arrays {
    std::unique_ptr<CoinBigIndex[]> start;
    std::unique_ptr<int[]> index;
    std::unique_ptr<double[]> value;
    std::unique_ptr<double[]> cost;
    int cols = 0;
    CoinBigIndex nnz = 0;
  };
  Arrays arrays(const std::vector<std::int64_t>* ys, bool with_rim, std::int64_t nnz) const {
    const auto each_y = [&](auto&& f) {
      if (!ys) {
        for (std::int64_t c = 0; c < y_cols; ++c) f(c);
      } else {
        for (const auto c : *ys) f(c);
      }
    };
    Arrays a;
    const int rim = with_rim ? sinks + nhubs : 0;
    a.cols = (ys ? static_cast<int>(ys->size()) : y_cols) + rim;
    if (nnz < 0) {
      nnz = 0;
      each_y([&](std::int64_t c) { for_each_entry(c, [&](int, double) { ++nnz; }); });
      for (int i = 0; i < (with_rim ? sinks : 0); ++i) for_each_sink_entry(i, [&](int, double) { ++nnz; });
      for (int h = 0; h < (with_rim ? nhubs : 0); ++h) for_each_hub_entry(h, [&](int, double) { ++nnz; });
    }
    if (nnz > std::numeric_limits<CoinBigIndex>::max()) throw InputError("LP has too many nonzeros for CLP");
    a.nnz = static_cast<CoinBigIndex>(nnz);
    a.start.reset(new CoinBigIndex[static_cast<std::size_t>(a.cols) + 1]);
    a.index.reset(new int[static_cast<std::size_t>(nnz)]);
    a.value.reset(new double[static_cast<std::size_t>(nnz)]);
    a.cost.reset(new double[static_cast<std::size_t>(a.cols)]);
    CoinBigIndex pos = 0;
    int col = 0;
    const auto put = [&](int r, double v) {
      a.index[pos] = r;
      a.value[pos++] = v;
    };
    const auto occupancy = [&] {
      each_y([&](std::int64_t c) {
        a.cost[col] = m->cost[static_cast<std::size_t>(c)];
        a.start[col++] = pos;
        for_each_entry(c, put);
      });
    };
    const auto rim_columns = [&] {
      for (int i = 0; i < (with_rim ? sinks : 0); ++i) {
        a.cost[col] = 0.0;
        a.start[col++] = pos;
        for_each_sink_entry(i, put);
      }
      for (int h = 0; h < (with_rim ? nhubs : 0); ++h) {
        a.cost[col] = 0.0;
        a.start[col++] = pos;
        for_each_hub_entry(h, put);
      }
    };
    if (columns == LpColumns::kAll) {
      occupancy();
      rim_columns();
    } else {
      rim_columns();
      occupancy();
    }
    a.start[col] = pos;
    if (pos != a.nnz) throw std::logic_error("CmdpLp: nonzero count mismatch");
    return a;
  }

  /// Gives CLP its first columns: the rows in their bounds, and the matrix taken over from our
  /// arrays (CoinPackedMatrix::assignMatrix: no copy of it is ever made).
  void load(Arrays a, double delta) {
    // CLP's own arrays in their default state (columns in [0, inf), rows free, costs 0), written
    // in place: no bound array of ours, no empty matrix, nothing else copied.
    model.resize(rows, a.cols);
    std::copy_n(a.cost.get(), a.cols, model.objective());
    double* rowlb = model.rowLower();
    double* rowub = model.rowUpper();
    std::fill_n(rowlb, rows, 0.0);
    std::fill_n(rowub, rows, 0.0);
    rowlb[m->initial_state()] = rowub[m->initial_state()] = 1.0;
    rowlb[risk_row] = -COIN_DBL_MAX;
    rowub[risk_row] = delta;
    auto matrix = std::make_unique<CoinPackedMatrix>();
    int* length = nullptr;
    CoinBigIndex* start = a.start.release();
    int* index = a.index.release();
    double* value = a.value.release();
    matrix->assignMatrix(true, rows, a.cols, a.nnz, value, index, start, length);
    model.replaceMatrix(matrix.release(), true);
    loaded_nonzeros = a.nnz;
  }

  /// kPriced: makes CLP hold the occupancy columns `ys` (none held yet), appended in their order.
  void add(const std::vector<std::int64_t>& ys, double delta) {
    if (ys.empty()) return;
    const bool first = y_of.empty();
    Arrays a = arrays(&ys, first, -1);
    const int base = model.numberColumns();
    if (first) {
      y_of.assign(static_cast<std::size_t>(sinks + nhubs), -1);
      load(std::move(a), delta);
    } else {
      model.addColumns(a.cols, nullptr, nullptr, a.cost.get(), a.start.get(), a.index.get(), a.value.get());
      loaded_nonzeros += a.nnz;
    }
    const int first_y = first ? sinks + nhubs : base;
    for (std::size_t j = 0; j < ys.size(); ++j) {
      lp_col[static_cast<std::size_t>(ys[j])] = first_y + static_cast<int>(j);
      y_of.push_back(ys[j]);
    }
    solved = false;  // CLP re-creates its work areas for the new columns
  }

  /// The occupancy columns CLP does not hold whose reduced cost under CLP's row duals is below
  /// -kDualTolerance, in increasing order; both cores, each over half of the states.
  std::vector<std::int64_t> price_out() const {
    const double* pi = model.dualRowSolution();
    const auto scan = [&](int s0, int s1, std::vector<std::int64_t>& out) {
      constexpr int kReport = 65536;  // states between two progress reports
      for (std::int64_t c = std::int64_t{s0} * kNumActions; c < std::int64_t{s1} * kNumActions; ++c) {
        if (progress && c % (kReport * kNumActions) == 0 && c > std::int64_t{s0} * kNumActions)
          progress->add(kReport);
        if (lp_col[static_cast<std::size_t>(c)] >= 0) continue;
        if (reduced_cost(c, pi) < -kDualTolerance) out.push_back(c);
      }
    };
    std::vector<std::int64_t> low, high;
    const int mid = states / 2;
    std::thread other([&] { scan(mid, states, high); });
    scan(0, mid, low);
    other.join();
    low.insert(low.end(), high.begin(), high.end());
    return low;
  }
  double reduced_cost(std::int64_t c, const double* pi) const {
    double d = m->cost[static_cast<std::size_t>(c)];
    for_each_entry(c, [&](int r, double v) { d -= v * pi[r]; });
    return d;
  }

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
    const double* x = model.primalColumnSolution();
    if (columns == LpColumns::kAll) {
      out.y.assign(x, x + y_cols);
    } else {
      out.y.assign(static_cast<std::size_t>(y_cols), 0.0);
      for (std::size_t j = 0; j < y_of.size(); ++j)
        if (y_of[j] >= 0) out.y[static_cast<std::size_t>(y_of[j])] = x[j];
    }
    out.loaded = {rows, model.numberColumns(), loaded_nonzeros};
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

void CmdpLp::set_progress(common::Progress* progress) { impl_->progress = progress; }

CmdpLp::CmdpLp(const Cmdp& m, double delta, LpForm form, LpColumns columns) : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  auto& im = *impl_;
  im.m = &m;
  im.form = form;
  im.columns = columns;
  im.hubs = plan_hubs(m, form);
  im.states = m.state_count();
  const auto ny = m.column_count();
  im.sinks = sink_count(m, form);
  im.ugv_sinks = form != LpForm::kPaper ? static_cast<int>(m.ugv.size()) : 0;
  im.nhubs = im.hubs.count();
  im.hub_row = im.states + im.sinks;  // level-1 hubs, then level-2 hubs
  if (ny + im.sinks + im.nhubs > std::numeric_limits<int>::max() / 2) throw InputError("LP too large for CLP");
  im.y_cols = static_cast<int>(ny);
  im.rows = im.states + im.sinks + im.nhubs + 1;
  im.risk_row = im.rows - 1;
  const std::int64_t nnz = count_nonzeros(m, form, im.hubs);
  if (columns == LpColumns::kAll && nnz > std::numeric_limits<CoinBigIndex>::max())
    throw InputError("LP has too many nonzeros for CLP");
  size_ = {im.rows, im.y_cols + im.sinks + im.nhubs, nnz};
  im.model.setLogLevel(std::getenv("RDV_CLP_LOG") ? std::atoi(std::getenv("RDV_CLP_LOG")) : 0);
  if (columns == LpColumns::kAll) {
    im.load(im.arrays(nullptr, true, nnz), delta);
  } else {
    im.delta_before_load = delta;  // the column map waits for the first solve_warm
  }
  load_s_ = seconds_since(t0);
}

CmdpLp::~CmdpLp() = default;

void CmdpLp::set_delta(double delta) {
  if (impl_->model.numberRows() == 0) {
    impl_->delta_before_load = delta;
    return;
  }
  impl_->model.setRowUpper(impl_->risk_row, delta);
}

std::int64_t CmdpLp::basis_size(const std::vector<std::uint8_t>& actions, int extra_state, int extra_action) const {
  const auto& im = *impl_;
  if (static_cast<int>(actions.size()) != im.states) throw InputError("basis size: wrong policy size");
  std::int64_t e = 0;
  const auto count = [&](int, double) { ++e; };
  for (int s = 0; s < im.states; ++s) im.for_each_entry(std::int64_t{s} * kNumActions + actions[static_cast<std::size_t>(s)], count);
  if (extra_state >= 0)
    im.for_each_entry(std::int64_t{extra_state} * kNumActions + extra_action, count);
  else
    ++e;  // the risk row's slack
  for (int i = 0; i < im.sinks; ++i) im.for_each_sink_entry(i, count);
  for (int h = 0; h < im.nhubs; ++h) im.for_each_hub_entry(h, count);
  return im.rows + e;
}

std::vector<double> CmdpLp::reduced_costs() const {
  const auto& im = *impl_;
  std::vector<double> d(static_cast<std::size_t>(im.y_cols), 0.0);
  if (im.model.numberRows() == 0) return d;
  for (std::int64_t c = 0; c < im.y_cols; ++c) d[static_cast<std::size_t>(c)] = im.reduced_cost(c, im.model.dualRowSolution());
  return d;
}

LpSolution CmdpLp::solve_warm(const std::vector<std::uint8_t>& actions, int extra_state, int extra_action) {
  const auto t0 = std::chrono::steady_clock::now();
  auto& im = *impl_;
  auto& model = im.model;
  if (static_cast<int>(actions.size()) != im.states) throw InputError("warm start: wrong policy size");
  double load_s = 0.0;
  const auto add = [&](std::vector<std::int64_t> ys) {
    const auto t = std::chrono::steady_clock::now();
    im.add(ys, im.delta_before_load);
    load_s += seconds_since(t);
  };
  if (im.columns == LpColumns::kPriced) {  // the basis's columns CLP does not hold yet
    if (im.lp_col.empty()) im.lp_col.assign(static_cast<std::size_t>(im.y_cols), -1);
    std::vector<std::int64_t> missing;
    for (int s = 0; s < im.states; ++s) {
      const std::int64_t c = std::int64_t{s} * kNumActions + actions[static_cast<std::size_t>(s)];
      if (im.lp_col[static_cast<std::size_t>(c)] < 0) missing.push_back(c);
      if (s == extra_state) {
        const std::int64_t e = std::int64_t{s} * kNumActions + extra_action;
        if (e != c && im.lp_col[static_cast<std::size_t>(e)] < 0) missing.push_back(e);
      }
    }
    add(std::move(missing));
  }
  model.createStatus();
  const int ncols = model.numberColumns();
  for (int j = 0; j < ncols; ++j) model.setColumnStatus(j, ClpSimplex::atLowerBound);
  for (int g = 0; g < im.sinks + im.nhubs; ++g) {  // sinks and hubs are determined by y: always basic
    model.setColumnStatus(im.sink_col(g), ClpSimplex::basic);
    model.setRowStatus(im.states + g, ClpSimplex::atLowerBound);
  }
  for (int s = 0; s < im.states; ++s) {
    model.setColumnStatus(im.col_of(std::int64_t{s} * kNumActions + actions[static_cast<std::size_t>(s)]), ClpSimplex::basic);
    model.setRowStatus(s, ClpSimplex::atLowerBound);
  }
  if (extra_state >= 0) {
    model.setColumnStatus(im.col_of(std::int64_t{extra_state} * kNumActions + extra_action), ClpSimplex::basic);
    model.setRowStatus(im.risk_row, ClpSimplex::atUpperBound);
  } else {
    model.setRowStatus(im.risk_row, ClpSimplex::basic);
  }
  std::fill_n(model.primalColumnSolution(), ncols, 0.0);
  // The start is the exact optimum, CLP certifies it. Ties between actions at lambda* leave
  // rounding-level reduced costs (a few 1e-7 s measured), which CLP's default dual tolerance of
  // 1e-7 would "repair" by degenerate pivots costing seconds; 1e-6 s on costs of thousands of
  // seconds bounds the objective's error far below 1e-9 relative.
  model.setPrimalTolerance(1e-7);
  model.setDualTolerance(kDualTolerance);
  // Unscaled: the matrix is already well scaled (probabilities, unit diagonal), and scaling
  // 9 M nonzeros costs 0.2 s of a certificate that needs no pivot.
  model.scaling(0);
  // The matrix is built without duplicates or tiny entries (128: skip CLP's checks), and a
  // certificate without pivots has no use for a row copy (256: none is made, 9 M nonzeros less).
  model.setSpecialOptions(model.specialOptions() | 128 | 256);
  int iterations = 0;
  int rounds = 0;
  double pricing_s = 0.0;
  for (;;) {
    // Keep CLP's work areas and factorization (1) for the next delta of a sweep, which then skips
    // what it can of their initialization (4) while CLP's columns are the same: 50 delta at 26
    // levels 7 s of CPU instead of 31 s.
    common::progress_begin(im.progress, "CLP certificate", 0.0, "");
    model.primal(0, im.solved ? 1 | 4 : 1);
    im.solved = true;
    iterations += model.numberIterations();
    if (im.columns == LpColumns::kAll || model.status() != 0) break;
    ++rounds;
    const auto t_price = std::chrono::steady_clock::now();
    common::progress_begin(im.progress, "pricing round " + std::to_string(rounds), im.states, "states");
    auto more = im.price_out();
    pricing_s += seconds_since(t_price);
    if (more.empty()) break;
    // Negative reduced costs: CLP goes on from its basis with these columns (atLowerBound).
    const int before = model.numberColumns();
    add(std::move(more));
    for (int j = before; j < model.numberColumns(); ++j) model.setColumnStatus(j, ClpSimplex::atLowerBound);
  }
  common::progress_end(im.progress);
  auto out = im.finish(t0);
  out.iterations = iterations;
  out.pricing_rounds = rounds;
  out.pricing_s = pricing_s;
  out.load_s = load_s;
  out.solve_s -= load_s;
  return out;
}

LpSolution CmdpLp::solve_cold() {
  const auto t0 = std::chrono::steady_clock::now();
  if (impl_->columns != LpColumns::kAll) throw InputError("CmdpLp: a cold start needs every column (LpColumns::kAll)");
  // From scratch the simplex accumulates error over ~1e4 pivots: tighter tolerances keep its
  // objective within 1e-6 (relative) of the exact one (tests/unit/planner/test_solver.cpp).
  impl_->model.setPrimalTolerance(1e-9);
  impl_->model.setDualTolerance(1e-9);
  impl_->model.allSlackBasis(true);
  // Unscaled: the matrix is already well scaled (probabilities, unit diagonal), and with CLP's
  // scaling the primal simplex stopped at a non-optimal vertex on toy (1.3 % above the optimum).
  impl_->model.scaling(0);
  common::progress_begin(impl_->progress, "CLP cold start", 0.0, "");
  impl_->model.primal();
  common::progress_end(impl_->progress);
  auto out = impl_->finish(t0);
  return out;
}

}  // namespace rdv::planner
