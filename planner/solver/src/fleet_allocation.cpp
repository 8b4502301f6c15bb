#include "rdv/planner/fleet_allocation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <thread>
#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/mission_physics.hpp"
#include "rdv/common/risk_bound.hpp"

namespace rdv::planner {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The fleet's best responses at one λ: one per UAV, and their sums.
struct Joint {
  std::vector<FleetResponse> r;
  double time = 0.0;
  double risk = 0.0;
};

Joint joint_of(std::vector<FleetResponse> r) {
  Joint j;
  j.r = std::move(r);
  for (const auto& x : j.r) {
    j.time += x.value.expected_time_s;
    j.risk += x.value.risk;
  }
  return j;
}

/// The joint dual's line of `j` at λ: Σ T_i + λ (Σ R_i − δ).
double dual(const Joint& j, double lambda, double delta) { return j.time + lambda * (j.risk - delta); }

/// T + λ R, the order of a best response; ties (1e-12 relative) to the lower risk.
bool better(const PolicyValue& a, const PolicyValue& b, double lambda) {
  const double qa = a.expected_time_s + lambda * a.risk;
  const double qb = b.expected_time_s + lambda * b.risk;
  const double tol = 1e-12 * std::max(std::abs(qa), std::abs(qb));
  if (qa < qb - tol) return true;
  if (qa > qb + tol) return false;
  return a.risk < b.risk;
}

}  // namespace

const PolicyValue& ResponseCurve::at(double lambda) {
  const auto it = at_.find(lambda);
  if (it != at_.end()) return it->second;
  ++passes_;
  return at_.emplace(lambda, best_response(*model_, lambda).value).first->second;
}

const PolicyValue& ResponseCurve::min_risk() {
  if (!min_risk_) {
    ++passes_;
    min_risk_ = min_risk_policy(*model_).value;
  }
  return *min_risk_;
}

const PolicyValue* ResponseCurve::cached(double lambda) const {
  const auto it = at_.find(lambda);
  return it == at_.end() ? nullptr : &it->second;
}

UavOracle curve_oracle(ResponseCurve& c) {
  return {[&c](double lambda) { return FleetResponse{c.at(lambda), c.option()}; },
          [&c] { return FleetResponse{c.min_risk(), c.option()}; }};
}

UavOracle binding_free_oracle(std::vector<ResponseCurve*> curves) {
  if (curves.empty()) throw InputError("binding_free_oracle: a UAV needs at least one UGV");
  return {[curves](double lambda) {
            FleetResponse best{curves[0]->at(lambda), curves[0]->option()};
            for (std::size_t j = 1; j < curves.size(); ++j) {
              const auto& v = curves[j]->at(lambda);
              if (better(v, best.value, lambda)) best = {v, curves[j]->option()};
            }
            return best;
          },
          [curves] {
            FleetResponse best{curves[0]->min_risk(), curves[0]->option()};
            for (std::size_t j = 1; j < curves.size(); ++j) {
              const auto& v = curves[j]->min_risk();
              if (v.risk < best.value.risk - 1e-15 ||
                  (v.risk <= best.value.risk + 1e-15 && v.expected_time_s < best.value.expected_time_s))
                best = {v, curves[j]->option()};
            }
            return best;
          }};
}

const char* to_string(AllocationStatus s) {
  switch (s) {
    case AllocationStatus::kUnconstrained: return "unconstrained";
    case AllocationStatus::kConstrained: return "constrained";
    case AllocationStatus::kInfeasible: return "infeasible";
  }
  return "?";
}

RiskAllocation allocate_risk(const std::vector<UavOracle>& uavs, double delta, double rel_tol) {
  common::check_risk_bound(delta, "delta");
  if (uavs.empty()) throw InputError("allocate_risk: a fleet needs at least one UAV");
  const std::size_t n = uavs.size();
  RiskAllocation a;
  a.delta = delta;
  a.uavs.resize(n);
  auto at = [&](double lambda) {
    std::vector<FleetResponse> r;
    r.reserve(n);
    for (const auto& u : uavs) r.push_back(u.at(lambda));
    ++a.evaluations;
    a.lambdas.push_back(lambda);
    return joint_of(std::move(r));
  };
  Joint jmin;
  {
    std::vector<FleetResponse> r;
    for (const auto& u : uavs) r.push_back(u.min_risk());
    jmin = joint_of(std::move(r));
  }
  a.min_risk = jmin.risk;
  // Each UAV at one policy (low = high = `j`'s), plus an equal share of the slack δ − Σ risk:
  // its policy stays optimal for any δ_i above its risk (unconstrained, or the min-risk one).
  auto at_policies = [&](const Joint& j, double slack) {
    for (std::size_t i = 0; i < n; ++i) {
      auto& u = a.uavs[i];
      u.low = u.high = j.r[i];
      u.delta = j.r[i].value.risk + slack / static_cast<double>(n);
      u.expected_time_s = j.r[i].value.expected_time_s;
    }
  };
  // Feasibility on the risks as computed, without a tolerance (solve_lagrangian's rule).
  if (jmin.risk > delta) {
    a.status = AllocationStatus::kInfeasible;
    at_policies(jmin, 0.0);
    a.lower_bound = -kInf;
    a.expected_time_s = jmin.time;
    a.delta_sum = jmin.risk;
    return a;
  }
  const Joint j0 = at(0.0);
  a.lower_bound = dual(j0, 0.0, delta);
  if (j0.risk <= delta) {
    a.status = AllocationStatus::kUnconstrained;
    at_policies(j0, delta - j0.risk);
  } else {
    // The joint dual G(λ) = Σ_i min_π (T_i + λ R_i) − λ δ is concave and piecewise linear; a
    // joint best response is one of its lines (slope Σ R_i − δ). As solve_lagrangian does for
    // one UAV: intersect the lines of the two bracketing joint responses and ask every UAV for
    // its best response there, until it is no better than the intersection (both lines support
    // G at λ*), or it replaces one end.
    a.status = AllocationStatus::kConstrained;
    double lo = 0.0, hi = kInf;
    Joint plo = j0, phi = jmin;
    bool converged = false;
    auto intersect = [&](int max_open) {
      for (int guard = 0; guard < 200; ++guard) {
        if (!std::isfinite(hi) && guard >= max_open) return;
        const double slope_lo = plo.risk - delta;  // > 0
        const double slope_hi = phi.risk - delta;  // <= 0
        const double lx = (phi.time - plo.time) / (slope_lo - slope_hi);
        if (!(lx > lo && lx < hi)) {  // numerically converged
          converged = std::isfinite(hi);
          return;
        }
        const double gx = plo.time + lx * slope_lo;
        Joint p = at(lx);
        const double gp = dual(p, lx, delta);
        a.lower_bound = std::max(a.lower_bound, gp);
        if (gp >= gx - rel_tol * std::abs(gx)) {
          hi = lx;  // λ* found; the bracketing pair is optimal at lx
          converged = true;
          return;
        }
        if (p.risk > delta) {
          lo = lx;
          plo = std::move(p);
        } else {
          hi = lx;
          phi = std::move(p);
        }
      }
    };
    intersect(8);
    if (!converged && !std::isfinite(hi)) {  // geometric search from lo
      hi = lo > 0.0 ? 16.0 * lo : 1.0;
      phi = at(hi);
      while (phi.risk > delta) {
        a.lower_bound = std::max(a.lower_bound, dual(phi, hi, delta));
        lo = hi;
        plo = std::move(phi);
        hi *= 16.0;
        if (hi > 1e18) {  // no finite multiplier reaches δ: the min-risk policies do
          phi = jmin;
          hi = kInf;
          break;
        }
        phi = at(hi);
      }
      if (std::isfinite(hi)) {
        a.lower_bound = std::max(a.lower_bound, dual(phi, hi, delta));
        intersect(0);
        converged = true;
      }
    }
    if (!std::isfinite(hi)) {
      // Σ min risk = δ up to the last bits: each UAV flies its min-risk policy.
      a.lambda = lo;
      at_policies(jmin, delta - jmin.risk);
    } else {
      a.lambda = hi;
      // Every UAV's part of phi and of plo is optimal at λ* (their sums support G there and no
      // UAV's term can be below its own minimum), phi's of no more risk than plo's. Every δ_i
      // in its interval [phi_i, plo_i] has the value T_i + λ* (R_i − δ_i) of either end (V_i is
      // linear there), so any split of the slack δ − Σ phi_i over the intervals gives the same
      // Σ V_i. The split: the same fraction θ of every interval (independent of the UAVs'
      // order; identical UAVs get identical δ_i). A vertex (one UAV strictly inside) exists too,
      // and each UAV's exact solve randomizes in one state whatever its δ_i.
      double width_sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        auto& u = a.uavs[i];
        u.low = phi.r[i];
        u.high = plo.r[i];
        if (u.high.value.risk < u.low.value.risk) std::swap(u.low, u.high);
        width_sum += u.high.value.risk - u.low.value.risk;
      }
      const double theta = width_sum > 0.0 ? std::clamp((delta - phi.risk) / width_sum, 0.0, 1.0) : 0.0;
      for (auto& u : a.uavs) {
        const double base = u.low.value.risk;
        const double width = u.high.value.risk - base;
        u.delta = theta >= 1.0 ? u.high.value.risk : base + theta * width;
        u.mixed = width > 0.0 && theta > 0.0 && theta < 1.0;
        u.expected_time_s = u.low.value.expected_time_s + theta * (u.high.value.expected_time_s - u.low.value.expected_time_s);
      }
    }
  }
  // Σ δ_i <= δ exactly as computed: rounding of the fill may leave it an ulp above.
  auto sum = [&] {
    double s = 0.0;
    for (const auto& u : a.uavs) s += u.delta;
    return s;
  };
  for (int guard = 0; guard < 64 && sum() > delta; ++guard)
    for (auto it = a.uavs.rbegin(); it != a.uavs.rend(); ++it)
      if (it->delta > it->low.value.risk) {
        it->delta = std::nextafter(it->delta, 0.0);
        break;
      }
  a.delta_sum = sum();
  a.expected_time_s = 0.0;
  for (const auto& u : a.uavs) a.expected_time_s += u.expected_time_s;
  return a;
}

namespace {

/// Σ E[T] of an allocation, +inf when infeasible.
double score_of(const RiskAllocation& a) {
  return a.status == AllocationStatus::kInfeasible ? kInf : a.expected_time_s;
}

}  // namespace

BindingSearch search_binding(const std::vector<std::vector<ResponseCurve*>>& curves, double delta,
                             const std::vector<int>& start, const BindingSearchOptions& opt) {
  const std::size_t n = curves.size();
  if (n == 0) throw InputError("search_binding: a fleet needs at least one UAV");
  const std::size_t m = curves[0].size();
  for (const auto& c : curves)
    if (c.size() != m || m == 0) throw InputError("search_binding: every UAV needs a curve for every UGV");
  if (start.size() != n) throw InputError("search_binding: the start binding has the wrong size");
  BindingSearch out;
  out.bindings = 1;
  for (std::size_t i = 0; i < n; ++i)
    out.bindings = out.bindings > std::numeric_limits<std::int64_t>::max() / static_cast<std::int64_t>(m)
                       ? std::numeric_limits<std::int64_t>::max()
                       : out.bindings * static_cast<std::int64_t>(m);

  // The relaxation: every UAV picks its UGV with its policy. Its dual bound bounds every
  // binding's Σ E[T], and every curve is evaluated at its λ values.
  {
    std::vector<UavOracle> free;
    for (const auto& c : curves) free.push_back(binding_free_oracle(c));
    out.relaxed = allocate_risk(free, delta);
  }
  const std::vector<double> lambdas = out.relaxed.lambdas;
  // A binding's dual bound from the cached responses: max over the relaxation's λ of
  // Σ_i (T_ib(i) + λ R_ib(i)) − λ δ (weak duality: no allocation of that binding does better),
  // +inf when its min-risk policies already exceed δ.
  auto bound_of = [&](const std::vector<int>& b) {
    double min_risk = 0.0;
    for (std::size_t i = 0; i < n; ++i) min_risk += curves[i][static_cast<std::size_t>(b[i])]->min_risk().risk;
    if (min_risk > delta) return kInf;
    double best = -kInf;
    for (const double l : lambdas) {
      double g = -l * delta;
      for (std::size_t i = 0; i < n; ++i) {
        const auto* v = curves[i][static_cast<std::size_t>(b[i])]->cached(l);
        g += v->expected_time_s + l * v->risk;
      }
      best = std::max(best, g);
    }
    return best;
  };
  auto allocate = [&](const std::vector<int>& b) {
    std::vector<UavOracle> o;
    for (std::size_t i = 0; i < n; ++i) o.push_back(curve_oracle(*curves[i][static_cast<std::size_t>(b[i])]));
    ++out.scored;
    return allocate_risk(o, delta);
  };
  double best = kInf;
  auto forbidden = [&](const std::vector<int>& b) {
    if (opt.max_per_ugv > 0)
      for (std::size_t j = 0; j < m; ++j)
        if (std::count(b.begin(), b.end(), static_cast<int>(j)) > opt.max_per_ugv) return true;
    return std::find(opt.forbidden.begin(), opt.forbidden.end(), b) != opt.forbidden.end();
  };
  auto consider = [&](const std::vector<int>& b) {
    if (forbidden(b)) return kInf;
    auto a = allocate(b);
    const double s = score_of(a);
    if (s < best || out.binding.empty()) {
      best = s;
      out.binding = b;
      out.allocation = std::move(a);
    }
    return s;
  };
  auto prunable = [&](double bound) { return std::isfinite(best) && bound >= best - 1e-9 * std::abs(best); };

  out.start_time_s = forbidden(start) ? score_of(allocate(start)) : consider(start);
  if (out.relaxed.status == AllocationStatus::kInfeasible) {
    out.method = "exhaustive";  // every binding is infeasible: the relaxation's min risk exceeds δ
    out.pruned = out.bindings - 1;
    return out;
  }
  std::vector<int> relaxed_binding(n);
  for (std::size_t i = 0; i < n; ++i) relaxed_binding[i] = out.relaxed.uavs[i].low.option;

  if (out.bindings <= opt.exhaustive_limit) {
    // Best first: every binding's dual bound, ascending; score until the next bound reaches the
    // best score (every later binding is then no better).
    out.method = "exhaustive";
    std::vector<std::pair<double, std::vector<int>>> all;
    all.reserve(static_cast<std::size_t>(out.bindings));
    std::vector<int> b(n, 0);
    for (std::int64_t k = 0; k < out.bindings; ++k) {
      if (b != start) all.emplace_back(bound_of(b), b);
      for (std::size_t i = 0; i < n; ++i) {  // the next binding, UAV 0 fastest
        if (++b[i] < static_cast<int>(m)) break;
        b[i] = 0;
      }
    }
    std::stable_sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::size_t k = 0;
    for (; k < all.size(); ++k) {
      if (!std::isfinite(all[k].first) || prunable(all[k].first)) break;
      consider(all[k].second);
    }
    out.pruned = static_cast<std::int64_t>(all.size() - k);
    return out;
  }
  // Local search: from the better of the start and the relaxation's binding, move one UAV to
  // another UGV while that improves Σ E[T] (the best move each round); a move whose dual bound
  // reaches the best score is not allocated.
  out.method = "local";
  if (relaxed_binding != start) consider(relaxed_binding);
  for (bool improved = !out.binding.empty(); improved;) {
    improved = false;
    const std::vector<int> centre = out.binding;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < m; ++j) {
        if (static_cast<int>(j) == centre[i]) continue;
        auto b = centre;
        b[i] = static_cast<int>(j);
        if (prunable(bound_of(b))) {
          ++out.pruned;
          continue;
        }
        const double before = best;
        if (consider(b) < before - 1e-9 * std::abs(before)) improved = true;
      }
  }
  return out;
}

const char* to_string(ConflictRule r) {
  switch (r) {
    case ConflictRule::kIgnore: return "ignore";
    case ConflictRule::kDisjointWindows: return "disjoint_windows";
  }
  return "unknown";
}

std::vector<TimeWindow> rendezvous_windows(const Cmdp& m, const Policy& p) {
  if (p.state_count() != m.state_count()) throw InputError("rendezvous_windows: the policy is not of this model");
  const std::size_t G = m.ugv.size();
  // Which actions the policy takes with positive probability at an occupied state of each UGV state.
  std::vector<std::array<bool, kNumActions>> used(G);
  for (auto& u : used) u.fill(false);
  for (int s = 0; s < m.state_count(); ++s) {
    if (!p.occupied[static_cast<std::size_t>(s)]) continue;
    const auto g = static_cast<std::size_t>(m.state_g[static_cast<std::size_t>(s)]);
    for (int a = 0; a < kNumActions; ++a)
      if (p.probs[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)] > 0.0) used[g][static_cast<std::size_t>(a)] = true;
  }
  // Earliest and latest model time of every UGV state (a UGV state's successors come later in
  // the table: it is ordered by k).
  std::vector<double> lo(G, kInf), hi(G, -kInf);
  if (G > 0) lo[0] = hi[0] = 0.0;
  const auto& sc = m.world->scenario;
  std::vector<TimeWindow> w;
  for (std::size_t g = 0; g < G; ++g) {
    if (!std::isfinite(lo[g])) continue;
    for (int a = 0; a < kNumActions; ++a) {
      if (!used[g][static_cast<std::size_t>(a)]) continue;
      const UgvStep& st = m.ugv_steps[g][static_cast<std::size_t>(a)];
      if (st.next_g >= 0) {
        const auto n = static_cast<std::size_t>(st.next_g);
        lo[n] = std::min(lo[n], lo[g] + st.duration_s);
        hi[n] = std::max(hi[n], hi[g] + st.duration_s);
      }
      if (is_rendezvous(static_cast<Action>(a))) {
        const double v = common::uav_speed(sc, is_best_range(static_cast<Action>(a)));
        w.push_back({lo[g], hi[g] + st.duration_s - st.second_leg_m / v});
      }
    }
  }
  std::sort(w.begin(), w.end(), [](const TimeWindow& x, const TimeWindow& y) { return x.from_s < y.from_s; });
  std::vector<TimeWindow> merged;
  for (const auto& x : w) {
    if (!merged.empty() && x.from_s <= merged.back().to_s)
      merged.back().to_s = std::max(merged.back().to_s, x.to_s);
    else
      merged.push_back(x);
  }
  return merged;
}

bool windows_overlap(const std::vector<TimeWindow>& a, const std::vector<TimeWindow>& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i].to_s < b[j].from_s) {
      ++i;
    } else if (b[j].to_s < a[i].from_s) {
      ++j;
    } else {
      return true;
    }
  }
  return false;
}

FleetPlan plan_fleet(const common::Fleet& fleet, double delta, const FleetPlanOptions& opt) {
  common::check_risk_bound(delta, "delta");
  const int n = fleet.uav_count();
  const int m = fleet.ugv_count();
  if (opt.binding) {
    if (static_cast<int>(opt.binding->size()) != n) throw InputError("plan_fleet: the binding names the wrong number of UAVs");
    for (const int g : *opt.binding)
      if (g < 0 || g >= m) throw InputError("plan_fleet: the binding names an unknown UGV");
  }
  auto pair_name = [&](int i, int j) {
    return fleet.uavs[static_cast<std::size_t>(i)].id + " (with " + fleet.ugvs[static_cast<std::size_t>(j)].id + ")";
  };
  FleetPlan plan;
  plan.delta = delta;
  // The models: every pair for a search, the binding's pairs for a fixed one.
  const auto t_models = Clock::now();
  std::vector<std::vector<std::shared_ptr<const common::World>>> worlds(static_cast<std::size_t>(n),
                                                                         std::vector<std::shared_ptr<const common::World>>(static_cast<std::size_t>(m)));
  std::vector<std::vector<std::unique_ptr<ModelSolver>>> solvers(static_cast<std::size_t>(n));
  std::vector<std::vector<std::unique_ptr<ResponseCurve>>> curves(static_cast<std::size_t>(n));
  // The worlds and the guard, in pair order; then the models on up to two threads (each pair's
  // model only reads its world; build_cmdp splits large epochs over a second thread of its own).
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i) {
    solvers[static_cast<std::size_t>(i)].resize(static_cast<std::size_t>(m));
    curves[static_cast<std::size_t>(i)].resize(static_cast<std::size_t>(m));
    for (int j = 0; j < m; ++j) {
      if (opt.binding && (*opt.binding)[static_cast<std::size_t>(i)] != j) continue;
      try {
        common::Scenario s = fleet.pair(i, j);
        s.planning.delta = delta;
        auto world = std::make_shared<const common::World>(std::move(s));
        if (opt.before_model) opt.before_model(i, j, world);
        worlds[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = std::move(world);
      } catch (const rdv::Error& e) {
        throw rdv::Error(pair_name(i, j) + ": " + e.what());
      }
      pairs.emplace_back(i, j);
    }
  }
  const int threads = std::min<int>(static_cast<int>(pairs.size()), std::clamp<int>(static_cast<int>(std::thread::hardware_concurrency()), 1, 2));
  std::vector<std::exception_ptr> errors(pairs.size());
  std::atomic<std::size_t> next{0};
  auto build = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < pairs.size();) {
      const auto [i, j] = pairs[k];
      try {
        const auto& world = worlds[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        SolveOptions o = opt.solve;
        o.delta = delta;
        o.disc = discretization_of(world->scenario);
        if (threads > 1) o.progress = nullptr;  // one progress bar is not shared between threads
        auto solver = std::make_unique<ModelSolver>(world, o);
        curves[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
            std::make_unique<ResponseCurve>(*solver->model(), j);
        solvers[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = std::move(solver);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(build);
    build();
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!errors[k]) continue;
    try {
      std::rethrow_exception(errors[k]);
    } catch (const rdv::Error& e) {
      throw rdv::Error(pair_name(pairs[k].first, pairs[k].second) + ": " + e.what());
    }
  }
  plan.models_s = since(t_models);

  const FleetPlan base = plan;  // the models' part
  // One plan: the search under `so`, the allocation, each UAV's certificate and windows.
  auto certify = [&](const BindingSearchOptions& so) {
  FleetPlan plan = base;
  const auto t_search = Clock::now();
  if (opt.binding) {
    std::vector<UavOracle> o;
    for (int i = 0; i < n; ++i)
      o.push_back(curve_oracle(*curves[static_cast<std::size_t>(i)][static_cast<std::size_t>((*opt.binding)[static_cast<std::size_t>(i)])]));
    plan.search.method = "fixed";
    plan.search.binding = *opt.binding;
    plan.search.bindings = 1;
    plan.search.scored = 1;
    plan.search.allocation = allocate_risk(o, delta);
    plan.search.start_time_s = score_of(plan.search.allocation);
  } else {
    std::vector<std::vector<ResponseCurve*>> c(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) c[static_cast<std::size_t>(i)].push_back(curves[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].get());
    std::vector<int> rr(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) rr[static_cast<std::size_t>(i)] = i % m;
    plan.search = search_binding(c, delta, rr, so);
  }
  for (const auto& row : curves)
    for (const auto& c : row)
      if (c) plan.passes += c->passes();
  plan.search_s = since(t_search);
  const auto& alloc = plan.search.allocation;
  if (alloc.status == AllocationStatus::kInfeasible) return plan;

  // Each UAV's part, certified by today's exact solve at its δ_i.
  const auto t_certify = Clock::now();
  for (int i = 0; i < n; ++i) {
    const int j = plan.search.binding[static_cast<std::size_t>(i)];
    FleetUavPlan u;
    u.ugv = j;
    u.delta = alloc.uavs[static_cast<std::size_t>(i)].delta;
    common::Scenario s = worlds[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]->scenario;
    const auto t = Clock::now();
    try {
      if (opt.lagrangian_only) {
        s.planning.delta = u.delta;
        u.world = std::make_shared<const common::World>(std::move(s));
        SolveOptions o = opt.solve;
        o.delta = u.delta;
        o.disc = discretization_of(u.world->scenario);
        u.result = solve_lagrangian_only(u.world, o);
      } else {
        u.world = worlds[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        auto& solver = *solvers[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        u.result = solver.solve(u.delta);
        // A δ_i that is exactly a pure policy's risk as the backward pass computed it can be an
        // ulp below that policy's forward-pass risk; with no randomized state to absorb the
        // ulp, solve() then falls back to the min-risk policy (enforce_risk_bound). A δ_i a
        // hair lower gives the mix of that policy and a safer one, at the same value to ~1e-12.
        const double want = alloc.uavs[static_cast<std::size_t>(i)].expected_time_s;
        for (const double shrink : {1e-12, 1e-10, 1e-8}) {
          if (u.result.status != SolveStatus::kOptimal ||
              u.result.policy->info.expected_time_s <= want + 1e-9 * std::abs(want))
            break;
          const double d = u.delta * (1.0 - shrink);
          auto again = solver.solve(d);
          if (again.status != SolveStatus::kOptimal ||
              again.policy->info.expected_time_s >= u.result.policy->info.expected_time_s)
            continue;
          u.result = std::move(again);
          u.delta = d;
          ++plan.reallocated;
        }
      }
    } catch (const rdv::Error& e) {
      throw rdv::Error(pair_name(i, j) + ": " + e.what());
    }
    u.solve_s = since(t);
    if (u.result.policy && u.result.model) u.windows = rendezvous_windows(*u.result.model, *u.result.policy);
    if (u.result.policy) plan.certified_time_s += u.result.policy->info.expected_time_s;
    plan.uavs.push_back(std::move(u));
  }
  plan.certify_s = since(t_certify);
  // The conflict rule: two UAVs on one UGV whose windows overlap.
  plan.conflicts = opt.conflicts;
  plan.conflict_free = true;
  for (int i = 0; i < n && plan.conflict_free; ++i)
    for (int k = i + 1; k < n && plan.conflict_free; ++k)
      if (plan.uavs[static_cast<std::size_t>(i)].ugv == plan.uavs[static_cast<std::size_t>(k)].ugv &&
          windows_overlap(plan.uavs[static_cast<std::size_t>(i)].windows, plan.uavs[static_cast<std::size_t>(k)].windows))
        plan.conflict_free = false;
  return plan;
  };
  BindingSearchOptions search_opt = opt.search;
  std::optional<FleetPlan> first;
  int attempt_balanced = 0;
  double search_total = 0.0, certify_total = 0.0;  // over every plan the rule certified
  for (int attempt = 1;; ++attempt) {
    plan = certify(search_opt);
    search_total += plan.search_s;
    certify_total += plan.certify_s;
    plan.conflict_plans = attempt;
    if (plan.search.allocation.status == AllocationStatus::kInfeasible || plan.uavs.empty()) {
      if (!first) return plan;
      plan = *first;  // every binding left is forbidden or infeasible
      plan.conflict_free = false;
      plan.conflict_plans = attempt - 1;
      break;
    }
    if (plan.conflict_free || opt.conflicts == ConflictRule::kIgnore || opt.binding) break;
    if (!first) first = plan;
    if (attempt >= opt.conflict_tries) break;
    search_opt.forbidden.push_back(plan.search.binding);
  }
  if (!plan.conflict_free && first && opt.conflicts == ConflictRule::kDisjointWindows) {
    // No conflict-free binding among the tries: the best binding with at most ceil(n / m) UAVs
    // per UGV (the first plan when it is one, or when no balanced binding is feasible), marked.
    const int tries = plan.conflict_plans;
    const int cap = (n + m - 1) / m;
    bool first_balanced = true;
    for (int j = 0; j < m; ++j)
      if (std::count(first->search.binding.begin(), first->search.binding.end(), j) > cap) first_balanced = false;
    if (first_balanced) {
      plan = *first;
    } else {
      search_opt = opt.search;
      search_opt.max_per_ugv = cap;
      ++attempt_balanced;
      plan = certify(search_opt);
      search_total += plan.search_s;
      certify_total += plan.certify_s;
      if (plan.search.allocation.status == AllocationStatus::kInfeasible || plan.uavs.empty()) plan = *first;
      else plan.balanced = true;
    }
    plan.conflict_free = false;
    plan.conflict_plans = tries + (plan.balanced ? 1 : 0);
  }
  (void)attempt_balanced;
  plan.search_s = search_total;
  plan.certify_s = certify_total;
  auto gap_to = [&](double bound) {
    return plan.certified_time_s > 0.0 ? (plan.certified_time_s - bound) / plan.certified_time_s : 0.0;
  };
  plan.gap = gap_to(plan.search.allocation.lower_bound);
  if (plan.search.method != "fixed") plan.binding_gap = gap_to(plan.search.relaxed.lower_bound);
  return plan;
}

}  // namespace rdv::planner
