#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "rdv/common/error.hpp"
#include "rdv/common/world.hpp"
#include "rdv/planner/cmdp.hpp"

namespace rdv::planner {

/// A model, a trial batch or a sweep that would need more memory than allowed (--max-memory).
/// The message says the size, the estimate and how to proceed.
class ModelTooLarge : public InputError {
 public:
  using InputError::InputError;
};

/// A solve estimated to take longer than allowed (--max-time). Exit code 1, as ModelTooLarge.
class SolveTooLong : public InputError {
 public:
  using InputError::InputError;
};

/// The size of the CMDP and LP that build_cmdp + solve would make, estimated before the model
/// is allocated (docs/input_validation.md, "Model-size guard"): two pilot models at coarse grids
/// (41 and 61 levels) are built and counted, the states are extrapolated linearly in the number
/// of levels and the transitions per column linearly too (a leg's energy spread covers a fixed
/// share of the battery, so a column's successors grow with the levels). With 61 levels or
/// fewer the model itself is counted.
/// The work of a solve, from which its time is estimated (solve_seconds).
struct SolveWork {
  double states = 0.0;
  double ugv_states = 0.0;
  double columns = 0.0;
  double transitions = 0.0;
  double rows = 0.0;            ///< the LP's rows (states, UGV failure sinks, epochs, hubs)
  double held_nonzeros = 0.0;   ///< the nonzeros of the warm start's basis columns CLP is given
  double passes = 0.0;          ///< the Lagrangian's best-response passes
  bool clp = true;              ///< CLP certifies (else the Lagrangian's dual bound does)
};

/// The phases' times of a solve of that work on this machine (docs/input_validation.md, "Time
/// estimate": the coefficients measured on toy and isr_paper, 101 to 30 001 levels).
struct SolveTime {
  double build_s = 0.0;       ///< the model (transitions)
  double lagrangian_s = 0.0;  ///< the best-response passes (and the mixing bisection)
  double clp_s = 0.0;         ///< CLP's load, certificate and the pricing (0 without CLP)
  double total_s = 0.0;
};
SolveTime solve_seconds(const SolveWork& w);

struct ModelSizeEstimate {
  int battery_levels = 0;
  double ugv_states = 0.0;
  double states = 0.0;
  double columns = 0.0;
  double transitions = 0.0;
  double lp_nonzeros = 0.0;
  double bytes = 0.0;     ///< peak memory of a solve (model, LP arrays, CLP's copies, policy)
  bool exact = false;     ///< counted on the model itself (61 levels or fewer)
  double estimate_s = 0.0;
  /// The time estimate: the work extrapolated from the larger pilot, which is also solved by
  /// the Lagrangian (its passes and the size of its warm start's basis), and its phases' times.
  SolveWork work;
  SolveTime time;
};

/// `delta`: the risk bound the solve is for (its basis, hence CLP's part, depends on it;
/// negative: the scenario's planning.delta).
ModelSizeEstimate estimate_model_size(std::shared_ptr<const common::World> world, const Discretization& disc,
                                      double delta = -1.0);

/// The Lagrangian's passes at `levels` from `pilot_passes` measured at `pilot_levels`: they grow
/// by about one per doubling of the grid (measured: isr_paper 10 -> 13 from 101 to 301 levels,
/// toy 13 -> 17 from 1001 to 30 001).
double extrapolate_passes(double pilot_passes, int pilot_levels, int levels);

/// Peak bytes of a solve for a model of these counts (the structural formula of the guard).
double solve_bytes(double states, double ugv_states, int battery_levels, double lp_nonzeros);

/// The default --max-memory: 80 % of the memory the machine has available now
/// (MemAvailable in /proc/meminfo; 4 GiB when that cannot be read).
std::uint64_t default_max_memory_bytes();

/// Parses a memory size: "12G", "512M", "2.5GiB", "1000000" (bytes). Throws InputError.
std::uint64_t parse_memory_size(const std::string& text);

/// "1.23 GiB" etc.
std::string format_bytes(double bytes);

/// Throws ModelTooLarge when `e.bytes` exceeds `max_bytes`.
void check_model_size(const ModelSizeEstimate& e, std::uint64_t max_bytes);

/// Throws SolveTooLong when `e.time.total_s` exceeds `max_s` (0: no limit).
void check_solve_time(const ModelSizeEstimate& e, double max_s);

/// "45 s", "3.2 min", "1.5 h".
std::string format_seconds(double s);

/// The hook solve() calls before building anything: estimate, then check (no-op when
/// max_bytes and max_s are 0).
void guard_model_size(const std::shared_ptr<const common::World>& world, const Discretization& disc,
                      std::uint64_t max_bytes, double max_s = 0.0, double delta = -1.0);

/// Throws ModelTooLarge when `count` items of `bytes_each` exceed `max_bytes`; `what` names the
/// option (e.g. "--trials 2000000000").
void check_batch_size(const std::string& what, double count, double bytes_each, std::uint64_t max_bytes,
                      const std::string& how);

}  // namespace rdv::planner
