#pragma once

// The joint fleet planner's first version (docs/solver.md, "Fleets: joint risk allocation"):
// minimize Σ_i E[T_i] subject to Σ_i P(UAV i fails) <= δ (the union bound then gives
// P(any UAV fails) <= δ). The Lagrangian of that one constraint decomposes per UAV with one
// common multiplier λ; each UAV's part is today's single-pair Lagrangian (best_response), so the
// allocator searches the common λ* at which the fleet's summed best-response risk crosses δ (the
// line intersections of solve_lagrangian, on the sum of the UAVs' dual functions), hands each
// UAV a risk δ_i between its policies of least and most risk optimal at λ* (Σ δ_i <= δ), and
// the exact single-pair solve at δ_i certifies each UAV's part as today. Which UGV
// each UAV is bound to is searched over the bindings (exhaustive with the dual bound's pruning for
// small fleets, a local search for large ones), each scored by its allocation's Σ E[T_i].
// Nothing here knows of missions, simulation or DDS.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rdv/common/fleet.hpp"
#include "rdv/planner/lagrangian.hpp"
#include "rdv/planner/policy.hpp"
#include "rdv/planner/solve.hpp"

namespace rdv::planner {

/// One best response's value and the option it came from (the UGV index of the model).
struct FleetResponse {
  PolicyValue value;
  int option = 0;
};

/// The best responses of one model, cached by λ (they do not depend on δ).
class ResponseCurve {
 public:
  explicit ResponseCurve(const Cmdp& m, int option = 0) : model_(&m), option_(option) {}
  /// best_response(m, λ)'s value (ties to the lower risk); one backward pass, or none when cached.
  const PolicyValue& at(double lambda);
  /// min_risk_policy(m)'s value.
  const PolicyValue& min_risk();
  /// The value at λ when it was computed already.
  const PolicyValue* cached(double lambda) const;
  int option() const { return option_; }
  int passes() const { return passes_; }

 private:
  const Cmdp* model_;
  int option_;
  std::map<double, PolicyValue> at_;
  std::optional<PolicyValue> min_risk_;
  int passes_ = 0;
};

/// What the allocator asks of UAV i: its best response at λ (ties to the lower risk) and its
/// min-risk policy. For a fixed binding that is one ResponseCurve; with every UGV open to it, the
/// best of its curves (binding_free_oracle).
struct UavOracle {
  std::function<FleetResponse(double lambda)> at;
  std::function<FleetResponse()> min_risk;
};
UavOracle curve_oracle(ResponseCurve& c);
/// The UAV that picks its UGV with its policy: at λ the curve of least T + λ R (ties to the
/// lower risk, then the lower UGV index).
UavOracle binding_free_oracle(std::vector<ResponseCurve*> curves);

enum class AllocationStatus {
  kUnconstrained,  ///< the time-optimal policies already have Σ risk <= δ (λ* = 0)
  kConstrained,    ///< λ* > 0: Σ δ_i = δ
  kInfeasible,     ///< δ is below the fleet's Σ min risk
};
const char* to_string(AllocationStatus s);

struct UavAllocation {
  double delta = 0.0;   ///< δ_i, the risk allocated to this UAV
  FleetResponse low;    ///< its policy of least risk optimal at λ* (the min-risk policy when infeasible)
  FleetResponse high;   ///< of most risk (equal to low when nothing is mixed)
  bool mixed = false;   ///< low.risk < δ_i < high.risk (every UAV gets the same fraction θ of its interval)
  /// V_i(δ_i) on the segment of low and high: the relaxation's value of this UAV at δ_i (its exact
  /// single-pair solve at δ_i gives this value: Fleet tests, docs/solver.md).
  double expected_time_s = 0.0;
};

struct RiskAllocation {
  AllocationStatus status = AllocationStatus::kInfeasible;
  double delta = 0.0;      ///< the joint bound
  double lambda = 0.0;     ///< the common multiplier λ*
  std::vector<UavAllocation> uavs;
  double delta_sum = 0.0;  ///< Σ δ_i <= δ
  double expected_time_s = 0.0;  ///< Σ V_i(δ_i)
  /// max over the λ evaluated of Σ_i min_π (T_i + λ R_i) − λ δ: no allocation of δ (and with
  /// binding_free_oracle, no binding either) has a smaller Σ E[T_i] (weak duality).
  double lower_bound = 0.0;
  double min_risk = 0.0;   ///< Σ_i the smallest achievable risk
  int evaluations = 0;     ///< λ values at which every UAV was asked
  /// The λ values evaluated (for the binding search's pruning).
  std::vector<double> lambdas;
};

/// The allocation of `delta` over the UAVs of `uavs` by one common multiplier (docs/solver.md,
/// "Fleets: joint risk allocation"). `rel_tol`: relative tolerance on the joint dual's value at
/// the breakpoint (the single-pair Lagrangian's).
RiskAllocation allocate_risk(const std::vector<UavOracle>& uavs, double delta, double rel_tol = 1e-12);

/// The search for the UAV -> UGV binding (docs/solver.md).
struct BindingSearchOptions {
  /// Up to this many bindings (m^n) the search is exhaustive (every binding scored or proven no
  /// better by its dual bound); above, a local search from the relaxation's binding and `start`.
  std::int64_t exhaustive_limit = 100000;
  /// Bindings the search must not return (the conflict rule's, plan_fleet): scored as infeasible.
  std::vector<std::vector<int>> forbidden;
  /// Above 0: bindings with more UAVs on one UGV are scored as infeasible too (the conflict
  /// rule's balanced fallback).
  int max_per_ugv = 0;
};
struct BindingSearch {
  std::vector<int> binding;       ///< UGV index per UAV
  RiskAllocation allocation;      ///< the binding's allocation
  RiskAllocation relaxed;         ///< every UAV free to pick its UGV: its lower_bound bounds every binding
  std::string method;             ///< "exhaustive" or "local"
  std::int64_t bindings = 0;      ///< m^n (saturated at INT64_MAX)
  int scored = 0;                 ///< bindings allocated
  std::int64_t pruned = 0;        ///< bindings proven no better without an allocation (exhaustive)
  double start_time_s = 0.0;      ///< Σ E[T_i] of `start`'s allocation (the round-robin binding's)
};
/// `curves[i][j]`: UAV i's curve on its pair with UGV j. `start`: a binding that is scored
/// first (the round robin). Ties keep the binding scored first.
BindingSearch search_binding(const std::vector<std::vector<ResponseCurve*>>& curves, double delta,
                             const std::vector<int>& start, const BindingSearchOptions& opt = {});

/// The conflict rule's windows (docs/solver.md, "Fleets: the conflict rule"): one interval of
/// mission time per (occupied UGV state, rendezvous action the policy takes there with positive
/// probability) — from the earliest time the model reaches that UGV state to the latest time
/// plus the action's commitment of the UGV (its meeting wait Δ and the recharge T, without the
/// UAV's return flight). Every rendezvous the policy can order on its model starts and ends its
/// use of the UGV inside one of them. Merged and sorted.
struct TimeWindow {
  double from_s = 0.0;
  double to_s = 0.0;
};
std::vector<TimeWindow> rendezvous_windows(const Cmdp& m, const Policy& p);
/// Whether two sorted window lists intersect (closed intervals).
bool windows_overlap(const std::vector<TimeWindow>& a, const std::vector<TimeWindow>& b);

/// How plan_fleet treats UAVs that share a UGV.
enum class ConflictRule {
  kIgnore,  ///< the binding search scores Σ E[T_i] only (each UAV's model has its UGV to itself)
  /// No two UAVs bound to one UGV may have overlapping rendezvous windows: a certified plan that
  /// has some is forbidden and the search runs again (at most `conflict_tries` plans); when no
  /// conflict-free binding is found, the fallback: the best binding with at most ceil(n / m) UAVs
  /// per UGV (FleetPlan::conflict_free false, FleetPlan::balanced true) — fewer conflicts, no
  /// bound claimed under coupling.
  kDisjointWindows,
};
const char* to_string(ConflictRule r);

/// The joint planner on a fleet: every pair's model (or the binding's only), the binding search,
/// the allocation, and each UAV's exact solve at its δ_i.
struct FleetPlanOptions {
  /// The solve's options for every pair (delta and disc are set per pair: disc from the pair's
  /// scenario, delta = δ_i).
  SolveOptions solve;
  bool lagrangian_only = false;           ///< certify by solve_lagrangian_only (--solver lagrangian)
  std::optional<std::vector<int>> binding;  ///< a fixed binding: no search
  BindingSearchOptions search;
  ConflictRule conflicts = ConflictRule::kIgnore;
  int conflict_tries = 8;  ///< plans certified at most under kDisjointWindows
  /// Called before pair (uav, ugv)'s model is built (a size guard); its rdv::Error names the pair.
  std::function<void(int uav, int ugv, const std::shared_ptr<const common::World>&)> before_model;
};
struct FleetUavPlan {
  int ugv = 0;
  double delta = 0.0;  ///< δ_i as certified (the allocation's, or lowered: FleetPlan::reallocated)
  std::shared_ptr<const common::World> world;  ///< the pair's scenario, planning.delta = δ_i
  SolveResult result;  ///< its exact solve at δ_i
  double solve_s = 0.0;  ///< wall time of that solve
  std::vector<TimeWindow> windows;  ///< rendezvous_windows of its certified policy
};
struct FleetPlan {
  double delta = 0.0;
  BindingSearch search;  ///< with a fixed binding: method "fixed", the binding's allocation only
  std::vector<FleetUavPlan> uavs;  ///< empty when the allocation is infeasible
  double certified_time_s = 0.0;   ///< Σ the certified solves' expected times
  /// (certified_time_s − the binding's dual bound) / certified_time_s: 0 (to ~1e-9) proves the
  /// allocation optimal over every allocation of δ to this binding's UAVs.
  double gap = 0.0;
  /// After a search, (certified_time_s − the relaxation's dual bound) / certified_time_s: 0
  /// proves the binding and its allocation optimal over every binding (each UAV one UGV for its
  /// tour); above 0, what at most a better binding (or a UAV randomizing its UGV) could gain.
  std::optional<double> binding_gap;
  int passes = 0;         ///< the allocation's and the search's backward passes
  /// UAVs certified at a δ_i lowered by 1e-12 to 1e-8 relative (FleetUavPlan::delta): their δ_i
  /// was a pure policy's risk to the last bit, where solve() fell back to the min-risk policy.
  int reallocated = 0;
  ConflictRule conflicts = ConflictRule::kIgnore;
  /// Whether no two UAVs bound to one UGV have overlapping rendezvous windows (always computed).
  bool conflict_free = true;
  int conflict_plans = 1;  ///< plans certified (more than 1: the conflict rule forbade some bindings)
  bool balanced = false;   ///< the conflict rule's fallback chose the plan (at most ceil(n / m) UAVs per UGV)
  double models_s = 0.0;  ///< building the pairs' models
  double search_s = 0.0;  ///< the allocation and the binding search
  double certify_s = 0.0; ///< the exact solves
};
/// Throws rdv::Error naming the pair ("uav2 (with ugv1): ...") when a pair's model cannot be built.
FleetPlan plan_fleet(const common::Fleet& fleet, double delta, const FleetPlanOptions& opt);

}  // namespace rdv::planner
