#include "rdv/planner/model_size.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/lp.hpp"
#include "rdv/planner/risk_bound.hpp"

namespace rdv::planner {

namespace {

constexpr int kPilotLo = 41;
constexpr int kPilotHi = 61;

struct Counts {
  int levels = 0;
  double ugv = 0.0;
  double states = 0.0;
  double columns = 0.0;
  double transitions = 0.0;
  double failing_columns = 0.0;  ///< columns with p_fail > 0 (one LP entry each)
  // With `solved`: the Lagrangian's solution of the model (for the time estimate).
  double passes = 0.0;
  double rows = 0.0;           ///< the LP's rows
  double held_nonzeros = 0.0;  ///< the nonzeros of its warm start's basis columns
  double held_forward = 0.0;   ///< of those, the forward columns' (their successors scale with the grid)
};

/// The nonzeros the guard counts (the sparse-risk form, without hubs).
double guard_nonzeros(const Counts& c) { return c.columns + c.transitions + c.failing_columns + 2.0 * c.ugv; }

Counts count(std::shared_ptr<const common::World> world, Discretization disc, int levels, bool solved, double delta) {
  disc.battery_levels = levels;
  const Cmdp m = build_cmdp(std::move(world), disc);
  Counts c;
  c.levels = levels;
  c.ugv = static_cast<double>(m.ugv.size());
  c.states = m.state_count();
  c.columns = static_cast<double>(m.column_count());
  c.transitions = static_cast<double>(m.transition_count());
  for (const double p : m.p_fail) c.failing_columns += p > 0.0;
  if (solved) {
    // The solve's own steps on the pilot: the Lagrangian's passes and its basis (as solve()
    // hands it to CLP). A few tenths of a second at 61 levels on isr_paper.
    const auto lag = solve_lagrangian(m, delta);
    c.passes = lag.iterations;
    const CmdpLp lp(m, delta, LpForm::kHubs, LpColumns::kPriced);
    c.rows = lp.size().rows;
    if (lag.status == LagrangianStatus::kInfeasible) {
      c.held_nonzeros = 0.0;
    } else {
      const bool mixed = lag.mixed.mix_state >= 0;
      const auto& basis = mixed ? lag.mixed.base : lag.feasible.action;
      c.held_nonzeros =
          static_cast<double>(lp.basis_size(basis, lag.mixed.mix_state, lag.mixed.mix_action)) - c.rows;
      // A forward column's entries: its own row, its successors, its failure sink.
      for (int s = 0; s < m.state_count(); ++s) {
        const auto a = static_cast<Action>(basis[static_cast<std::size_t>(s)]);
        if (is_rendezvous(a)) continue;
        const auto col = static_cast<std::int64_t>(s) * kNumActions + static_cast<std::int64_t>(a);
        double n = 1.0 + (m.p_fail[static_cast<std::size_t>(col)] > 0.0);
        m.for_each_successor(col, [&](std::int32_t, double) { n += 1.0; });
        c.held_forward += n;
      }
    }
  }
  return c;
}

double lerp_at(double x1, double y1, double x2, double y2, double x) { return y1 + (y2 - y1) * (x - x1) / (x2 - x1); }

}  // namespace

double solve_bytes(double states, double ugv_states, int battery_levels, double lp_nonzeros) {
  const double columns = kNumActions * states;
  // The model (cmdp.hpp): state_g/state_b, the dense (g, b) table, cost/p_fail/kernel/scale per
  // column (transitions are not stored: one kernel per leg and speed), twice for the copy when
  // the arrays grow.
  double b = 8.0 * states + 4.0 * ugv_states * battery_levels + 2.0 * 28.0 * columns;
  // The solve: Lagrangian passes (time/risk/count to go and a few pure policies), occupancies,
  // the policy's probabilities and metadata.
  b += (40.0 + 8.0 + 50.0) * states + 2.0 * 8.0 * columns + 32.0 * states;
  const double rows = states + ugv_states + 1.0;
  // CLP is given the warm start's basis when it can factorize it (CmdpLp::kMaxBasisSize): rows
  // plus the basis's entries, measured at 0.155-0.175 of lp_nonzeros (this estimate's count);
  // a tenth here, so that the memory is counted whenever CLP may run.
  if (rows + 0.1 * lp_nonzeros <= static_cast<double>(CmdpLp::kMaxBasisSize)) {
    // CLP holds the warm start's basis, one column per state (LpColumns::kPriced): a quarter
    // of the nonzeros measured at 101 and 301 levels, counted as half for the columns the
    // pricing or a sweep adds. Per held nonzero its matrix and the factorization's copies (36
    // bytes), about ten doubles per row and held column.
    b += 36.0 * 0.5 * lp_nonzeros + 80.0 * (states + ugv_states + rows);
  }
  return b + 32.0 * 1024 * 1024;  // the process itself: code, scenario, energy tables
}

namespace {

// The time model (docs/input_validation.md, "Time estimate"). Fitted (relative least squares)
// to `rdv_plan solve --json` on this machine (2 shared cores, load 2-5), toy at 1001, 3001,
// 10 001 and 30 001 levels and isr_paper at 101, 201 and 301 levels, each phase on the counts
// that drive it:
// - the model: the power distributions and set-up, each UGV state's rendezvous problems and
//   patrol steps, and marking each transition's successor (0.82-1.20 of the measured times);
constexpr double kBuildFixedS = 0.10;
constexpr double kBuildPerUgvStateS = 1.4e-5;
constexpr double kBuildPerTransitionS = 1.86e-9;
// - one best-response pass (both cores): each column's successors, and per column its sums
//   (0.91-1.12); the mixing bisection's forward passes are in these amortized costs;
constexpr double kPassPerTransitionS = 1.87e-9;
constexpr double kPassPerColumnS = 2.86e-8;
// - CLP: per row (its arrays, the pricing pass, the factorization of a diagonal-heavy basis)
//   and per held_nonzeros^2 / rows, the sum of the squared column lengths of a uniform basis
//   (the factorization's fill: toy's basis columns hold ~150 entries at 10 001 levels,
//   isr_paper's ~10); fitted (least squares) on the estimated counts, not the measured ones:
//   0.98-1.00 of the measured times from 1.2 to 12.7 s, 1.6-2.0 on the two below 0.3 s.
constexpr double kClpPerRowS = 2.82e-6;
constexpr double kClpPerSquaredEntryS = 5.3e-9;
// The basis's entries extrapolated from the pilot (work_at) came out 1.23-2.3 times the
// measured ones (1.23-1.56 from 10 001 levels on toy and on isr_paper): 0.7 of them are counted.
constexpr double kHeldCalibration = 0.7;

}  // namespace

SolveTime solve_seconds(const SolveWork& w) {
  SolveTime t;
  t.build_s = kBuildFixedS + kBuildPerUgvStateS * w.ugv_states + kBuildPerTransitionS * w.transitions;
  t.lagrangian_s = w.passes * (kPassPerTransitionS * w.transitions + kPassPerColumnS * w.columns);
  if (w.clp && w.rows > 0.0)
    t.clp_s = kClpPerRowS * w.rows + kClpPerSquaredEntryS * w.held_nonzeros * w.held_nonzeros / w.rows;
  t.total_s = t.build_s + t.lagrangian_s + t.clp_s;
  return t;
}

double extrapolate_passes(double pilot_passes, int pilot_levels, int levels) {
  if (levels <= pilot_levels) return pilot_passes;
  return pilot_passes + std::log2(static_cast<double>(levels) / pilot_levels);
}

namespace {

/// The work of the solve at `at` levels from the counts there and the solved pilot `hi`.
SolveWork work_at(const Counts& at, const Counts& hi, double delta) {
  SolveWork w;
  w.states = at.states;
  w.ugv_states = at.ugv;
  w.columns = at.columns;
  w.transitions = at.transitions;
  // The LP's rows grow with the states; the basis's entries with the model's nonzeros.
  w.rows = hi.states > 0.0 ? hi.rows * at.states / hi.states : at.states;
  // The basis's entries: per state, as at the pilot, with the forward columns' successors
  // scaled as the transitions per column (a rendezvous column is one hub entry at any grid).
  const double per_col_hi = hi.columns > 0.0 ? hi.transitions / hi.columns : 0.0;
  const double per_col = at.columns > 0.0 ? at.transitions / at.columns : 0.0;
  const double grow = per_col_hi > 0.0 ? per_col / per_col_hi : 1.0;
  w.held_nonzeros = hi.states > 0.0 ? kHeldCalibration * (at.states / hi.states) *
                                          (hi.held_forward * grow + (hi.held_nonzeros - hi.held_forward))
                                    : 0.0;
  w.passes = extrapolate_passes(hi.passes, hi.levels, at.levels);
  w.clp = delta >= kMinClpDelta && hi.held_nonzeros > 0.0 &&
          w.rows + w.held_nonzeros <= static_cast<double>(CmdpLp::kMaxBasisSize);
  return w;
}

}  // namespace

ModelSizeEstimate estimate_model_size(std::shared_ptr<const common::World> world, const Discretization& disc,
                                      double delta) {
  const auto t0 = std::chrono::steady_clock::now();
  if (delta < 0.0) delta = world->scenario.planning.delta;
  ModelSizeEstimate e;
  const int B = disc.battery_levels;
  e.battery_levels = B;
  Counts at;
  Counts hi;
  if (B <= kPilotHi) {
    at = count(world, disc, B, true, delta);
    hi = at;
    e.exact = true;
  } else {
    const Counts lo = count(world, disc, kPilotLo, false, delta);
    hi = count(world, disc, kPilotHi, true, delta);
    at.levels = B;
    at.ugv = std::max(lo.ugv, hi.ugv);
    at.states = std::max(hi.states, lerp_at(lo.levels, lo.states, hi.levels, hi.states, B));
    at.columns = kNumActions * at.states;
    const double per_col = std::max(hi.transitions / hi.columns, lerp_at(lo.levels, lo.transitions / lo.columns,
                                                                         hi.levels, hi.transitions / hi.columns, B));
    at.transitions = at.columns * per_col;
    at.failing_columns = at.columns * hi.failing_columns / hi.columns;
  }
  e.ugv_states = at.ugv;
  e.states = at.states;
  e.columns = at.columns;
  e.transitions = at.transitions;
  e.lp_nonzeros = guard_nonzeros(at);
  e.bytes = solve_bytes(e.states, e.ugv_states, B, e.lp_nonzeros);
  e.work = work_at(at, hi, delta);
  e.time = solve_seconds(e.work);
  e.estimate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

std::uint64_t default_max_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return static_cast<std::uint64_t>(0.8 * static_cast<double>(kib) * 1024.0);
  return 4ULL << 30;
}

std::uint64_t parse_memory_size(const std::string& text) {
  std::istringstream in(text);
  double v = 0.0;
  in >> v;
  std::string unit;
  in >> unit;
  if (in.fail() && !in.eof()) throw InputError("--max-memory: \"" + text + "\" is not a size (e.g. 8G, 512M)");
  double scale = 1.0;
  if (unit.empty() || unit == "B") scale = 1.0;
  else if (unit == "K" || unit == "KiB" || unit == "k") scale = 1024.0;
  else if (unit == "M" || unit == "MiB") scale = 1024.0 * 1024;
  else if (unit == "G" || unit == "GiB") scale = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TiB") scale = 1024.0 * 1024 * 1024 * 1024;
  else throw InputError("--max-memory: unknown unit \"" + unit + "\" in \"" + text + "\" (use K, M, G or T)");
  const double bytes = v * scale;
  if (!(bytes >= 1024.0 * 1024 && bytes <= 1024.0 * 1024 * 1024 * 1024 * 1024))
    throw InputError("--max-memory: \"" + text + "\" must be between 1M and 1024T");
  return static_cast<std::uint64_t>(bytes);
}

std::string format_bytes(double bytes) {
  char buf[48];
  if (bytes >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / (1024.0 * 1024 * 1024));
  else std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / (1024.0 * 1024));
  return buf;
}

void check_model_size(const ModelSizeEstimate& e, std::uint64_t max_bytes) {
  if (max_bytes == 0 || e.bytes <= static_cast<double>(max_bytes)) return;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "model too large: %d battery levels give %s%.3g states and %.3g LP nonzeros, about %s to solve, above "
                "--max-memory %s; use fewer --battery-levels, or raise --max-memory if the machine has the memory",
                e.battery_levels, e.exact ? "" : "an estimated ", e.states, e.lp_nonzeros, format_bytes(e.bytes).c_str(),
                format_bytes(static_cast<double>(max_bytes)).c_str());
  throw ModelTooLarge(buf);
}

std::string format_seconds(double s) {
  char buf[48];
  if (s < 100.0) std::snprintf(buf, sizeof buf, "%.3g s", s);
  else if (s < 6000.0) std::snprintf(buf, sizeof buf, "%.3g min", s / 60.0);
  else std::snprintf(buf, sizeof buf, "%.3g h", s / 3600.0);
  return buf;
}

void check_solve_time(const ModelSizeEstimate& e, double max_s) {
  if (!(max_s > 0.0) || e.time.total_s <= max_s) return;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "solve too long: %d battery levels give %s%.3g states and %.3g transitions, an estimated %s to solve "
                "(%s on this machine; docs/input_validation.md), above --max-time %s; use fewer --battery-levels, or "
                "raise --max-time",
                e.battery_levels, e.exact ? "" : "an estimated ", e.states, e.transitions,
                format_seconds(e.time.total_s).c_str(), e.work.clp ? "with CLP's certificate" : "certified by the dual bound",
                format_seconds(max_s).c_str());
  throw SolveTooLong(buf);
}

void guard_model_size(const std::shared_ptr<const common::World>& world, const Discretization& disc,
                      std::uint64_t max_bytes, double max_s, double delta) {
  if (max_bytes == 0 && !(max_s > 0.0)) return;
  const auto e = estimate_model_size(world, disc, delta);
  check_model_size(e, max_bytes);
  check_solve_time(e, max_s);
}

void check_batch_size(const std::string& what, double count, double bytes_each, std::uint64_t max_bytes,
                      const std::string& how) {
  const double bytes = count * bytes_each;
  if (max_bytes == 0 || bytes <= static_cast<double>(max_bytes)) return;
  throw ModelTooLarge(what + " needs about " + format_bytes(bytes) + " for its results, above --max-memory " +
                      format_bytes(static_cast<double>(max_bytes)) + "; " + how);
}

}  // namespace rdv::planner
