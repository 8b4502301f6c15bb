#include "rdv/planner/model_size.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "rdv/planner/lp.hpp"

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
};

Counts count(std::shared_ptr<const common::World> world, Discretization disc, int levels) {
  disc.battery_levels = levels;
  const Cmdp m = build_cmdp(std::move(world), disc);
  Counts c;
  c.levels = levels;
  c.ugv = static_cast<double>(m.ugv.size());
  c.states = m.state_count();
  c.columns = static_cast<double>(m.column_count());
  c.transitions = static_cast<double>(m.transition_count());
  for (const double p : m.p_fail) c.failing_columns += p > 0.0;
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

ModelSizeEstimate estimate_model_size(std::shared_ptr<const common::World> world, const Discretization& disc) {
  const auto t0 = std::chrono::steady_clock::now();
  ModelSizeEstimate e;
  const int B = disc.battery_levels;
  e.battery_levels = B;
  Counts at;
  if (B <= kPilotHi) {
    at = count(world, disc, B);
    e.exact = true;
  } else {
    const Counts lo = count(world, disc, kPilotLo);
    const Counts hi = count(world, disc, kPilotHi);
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
  e.lp_nonzeros = at.columns + at.transitions + at.failing_columns + 2.0 * at.ugv;
  e.bytes = solve_bytes(e.states, e.ugv_states, B, e.lp_nonzeros);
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

void guard_model_size(const std::shared_ptr<const common::World>& world, const Discretization& disc,
                      std::uint64_t max_bytes) {
  if (max_bytes == 0) return;
  check_model_size(estimate_model_size(world, disc), max_bytes);
}

void check_batch_size(const std::string& what, double count, double bytes_each, std::uint64_t max_bytes,
                      const std::string& how) {
  const double bytes = count * bytes_each;
  if (max_bytes == 0 || bytes <= static_cast<double>(max_bytes)) return;
  throw ModelTooLarge(what + " needs about " + format_bytes(bytes) + " for its results, above --max-memory " +
                      format_bytes(static_cast<double>(max_bytes)) + "; " + how);
}

}  // namespace rdv::planner
