#include "rdv/planner/lagrangian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace rdv::planner {

const char* to_string(LagrangianStatus s) {
  switch (s) {
    case LagrangianStatus::kUnconstrained: return "unconstrained";
    case LagrangianStatus::kConstrained: return "constrained";
    case LagrangianStatus::kInfeasible: return "infeasible";
  }
  return "?";
}

namespace {

/// One forward pass: `actions(s, f)` calls f(a, pi(a | s)) for the actions state s takes.
template <class Actions>
PolicyValue forward(const Cmdp& m, Actions&& actions, std::vector<double>* occupancy) {
  const int n = m.state_count();
  std::vector<double> x(static_cast<std::size_t>(n), 0.0);
  x[static_cast<std::size_t>(m.initial_state())] = 1.0;
  PolicyValue v;
  for (int s = 0; s < n; ++s) {
    const double xs = x[static_cast<std::size_t>(s)];
    if (xs == 0.0) continue;
    actions(s, [&](int a, double pa) {
      const double y = xs * pa;
      const std::size_t c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      v.risk += y * m.p_fail[c];
      v.expected_time_s += y * m.cost[c];
      if (is_rendezvous(static_cast<Action>(a))) v.expected_rendezvous += y;
      m.for_each_successor(static_cast<std::int64_t>(c),
                           [&](std::int32_t s2, double p) { x[static_cast<std::size_t>(s2)] += y * p; });
    });
  }
  if (occupancy) *occupancy = std::move(x);
  return v;
}

}  // namespace

PolicyValue evaluate(const Cmdp& m, const StochasticPolicy& probs, std::vector<double>* occupancy) {
  return forward(
      m,
      [&](int s, auto&& f) {
        for (int a = 0; a < kNumActions; ++a) {
          const double pa = probs[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)];
          if (pa != 0.0) f(a, pa);
        }
      },
      occupancy);
}

PolicyValue evaluate(const Cmdp& m, const std::vector<std::uint8_t>& actions) {
  // The same sums as the stochastic pass with one-hot rows (y = x * 1.0 = x), without them.
  return forward(m, [&](int s, auto&& f) { f(actions[static_cast<std::size_t>(s)], 1.0); }, nullptr);
}

namespace {

/// Backward pass choosing, per state, the action minimizing `better`'s order over
/// (time-to-go, risk-to-go) pairs; returns the policy and its value at s0.
/// `progress`: each epoch adds its share of the states (a pass adds 1).
template <class Less>
PurePolicy backward(const Cmdp& m, Less less, common::Progress* progress = nullptr) {
  const int n = m.state_count();
  std::vector<double> t(static_cast<std::size_t>(n)), r(static_cast<std::size_t>(n)), q(static_cast<std::size_t>(n));
  PurePolicy pol;
  pol.action.assign(static_cast<std::size_t>(n), 0);
  backward_layers(m, [&](int s_begin, int s_end) {
    for (int s = s_end - 1; s >= s_begin; --s) {
      double best_t = 0.0;
      double best_r = 0.0;
      double best_q = 0.0;
      int best_a = -1;
      for (int a = 0; a < kNumActions; ++a) {
        const std::size_t c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
        double ta = m.cost[c];
        double ra = m.p_fail[c];
        double qa = is_rendezvous(static_cast<Action>(a)) ? 1.0 : 0.0;
        m.for_each_successor(static_cast<std::int64_t>(c), [&](std::int32_t s2, double p) {
          ta += p * t[static_cast<std::size_t>(s2)];
          ra += p * r[static_cast<std::size_t>(s2)];
          qa += p * q[static_cast<std::size_t>(s2)];
        });
        if (best_a < 0 || less(ta, ra, best_t, best_r)) {
          best_t = ta;
          best_r = ra;
          best_q = qa;
          best_a = a;
        }
      }
      t[static_cast<std::size_t>(s)] = best_t;
      r[static_cast<std::size_t>(s)] = best_r;
      q[static_cast<std::size_t>(s)] = best_q;
      pol.action[static_cast<std::size_t>(s)] = static_cast<std::uint8_t>(best_a);
    }
    common::progress_add(progress, static_cast<double>(s_end - s_begin) / std::max(1, n));
  });
  pol.value = {r[0], t[0], q[0]};
  return pol;
}

}  // namespace

namespace {

/// Best response at lambda; ties (1e-12 relative) go to the lower risk, or with
/// `higher_risk` to the higher one, then to the lower action index.
PurePolicy best_response(const Cmdp& m, double lambda, bool higher_risk, common::Progress* progress = nullptr) {
  return backward(m, [lambda, higher_risk](double ta, double ra, double tb, double rb) {
    const double qa = ta + lambda * ra;
    const double qb = tb + lambda * rb;
    const double tol = 1e-12 * std::max(std::abs(qa), std::abs(qb));
    if (qa < qb - tol) return true;
    if (qa > qb + tol) return false;
    return higher_risk ? ra > rb : ra < rb;
  }, progress);
}

/// States reached with positive probability by `policy` (and `mix_action` in `mix_state`).
std::vector<std::uint8_t> reached_states(const Cmdp& m, const std::vector<std::uint8_t>& policy, int mix_state,
                                         std::uint8_t mix_action) {
  std::vector<std::uint8_t> reached(static_cast<std::size_t>(m.state_count()), 0);
  reached[static_cast<std::size_t>(m.initial_state())] = 1;
  for (int s = 0; s < m.state_count(); ++s) {  // states are in topological order
    const auto su = static_cast<std::size_t>(s);
    if (!reached[su]) continue;
    for (int pass = 0; pass < (s == mix_state ? 2 : 1); ++pass) {
      const auto c = su * kNumActions + (pass == 0 ? policy[su] : mix_action);
      m.for_each_successor(static_cast<std::int64_t>(c), [&](std::int32_t s2, double) {
        reached[static_cast<std::size_t>(s2)] = 1;  // every successor has probability > 0
      });
    }
  }
  return reached;
}

}  // namespace

PurePolicy best_response(const Cmdp& m, double lambda) { return best_response(m, lambda, false); }

namespace {
PurePolicy min_risk_policy(const Cmdp& m, common::Progress* progress) {
  return backward(m, [](double ta, double ra, double tb, double rb) {
    constexpr double kTol = 1e-15;
    if (ra < rb - kTol) return true;
    if (ra > rb + kTol) return false;
    return ta < tb;
  }, progress);
}
}  // namespace

PurePolicy min_risk_policy(const Cmdp& m) { return min_risk_policy(m, nullptr); }

LagrangianResult solve_lagrangian(const Cmdp& m, double delta, double rel_tol, LagrangianCache* cache,
                                  common::Progress* progress, double expected_passes) {
  common::progress_begin(progress, "lagrangian", expected_passes, "passes");
  struct EndPhase {  // the phase ends on every return
    common::Progress* p;
    ~EndPhase() { common::progress_end(p); }
  } end_phase{progress};
  // rel_tol: relative tolerance on the dual value at the breakpoint.
  LagrangianResult res;
  if (cache && cache->model != &m) *cache = LagrangianCache{&m, {}, {}, {}};
  auto dual = [delta](const PurePolicy& p, double lambda) {
    return p.value.expected_time_s + lambda * (p.value.risk - delta);
  };
  // Best responses do not depend on delta: a cache hit costs no pass.
  auto respond = [&](double lambda, bool higher_risk) {
    auto* table = cache ? (higher_risk ? &cache->risky : &cache->safe) : nullptr;
    if (table) {
      const auto it = table->find(lambda);
      if (it != table->end()) return it->second;
    }
    PurePolicy p = best_response(m, lambda, higher_risk, progress);
    ++res.iterations;
    if (table) table->emplace(lambda, p);
    return p;
  };
  if (cache && cache->min_risk) {
    res.min_risk = *cache->min_risk;
  } else {
    res.min_risk = min_risk_policy(m, progress);
    ++res.iterations;
    if (cache) cache->min_risk = res.min_risk;
  }
  // Feasibility is decided on the risks as computed, without a tolerance: a policy is only ever
  // called feasible when its risk is <= delta (delta = 0 needs a policy of risk exactly 0).
  constexpr double kRiskTol = 0.0;
  // A replan's model names the multiplier of the policy it replans (Cmdp::lambda_hint). For an
  // on-model replan that multiplier is optimal (docs/solver.md, "Replanning"): the best
  // responses there, ties to the lower and to the higher risk, bracket delta exactly, or the
  // lower-risk one is feasible with a duality gap within rel_tol (its risk is the budget up to
  // the budget's slack). Otherwise one probe 1/64 away on the side the hint's response points
  // to, then the intersections below (a far lambda* is found as from scratch). The risk of a
  // best response does not increase with lambda, so a response above delta at some lambda > 0
  // proves that lambda = 0 is above delta too.
  const double hint = m.lambda_hint;
  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  PurePolicy plo;
  PurePolicy phi = res.min_risk;  // with hi = infinity: the dual's line as lambda grows
  // The best responses at the final hi (ties to the lower, to the higher risk), when known.
  std::optional<PurePolicy> response_at_hi, risky_at_hi;
  bool have_lo = false;  // a response above delta at lo > 0: the constraint binds
  const bool use_hint = hint > 0.0 && std::isfinite(hint) && !(cache && !cache->safe.empty()) &&
                        res.min_risk.value.risk <= delta + kRiskTol;
  auto probe = [&](double lambda) {
    PurePolicy p = respond(lambda, false);
    res.lower_bound = std::max(res.lower_bound, dual(p, lambda));
    if (p.value.risk > delta) {
      lo = lambda;
      plo = std::move(p);
      return have_lo = true;
    }
    hi = lambda;
    phi = std::move(p);
    return false;
  };
  constexpr double kStep = 1.0 / 64;
  if (use_hint) {
    res.lower_bound = -std::numeric_limits<double>::infinity();
    if (probe(hint)) {
      probe(hint * (1.0 + kStep));
    } else {
      PurePolicy risky = respond(hint, true);
      if (risky.value.risk > delta) {  // both optimal at the hint, on either side of delta: lambda* = hint
        lo = hint;
        plo = std::move(risky);
        response_at_hi = phi;
        risky_at_hi = plo;
        have_lo = true;
      } else {
        const PurePolicy& best = risky.value.expected_time_s < phi.value.expected_time_s ? risky : phi;
        const double t = best.value.expected_time_s;
        if (t - res.lower_bound <= rel_tol * std::abs(t)) {  // feasible and optimal to rel_tol
          res.status = LagrangianStatus::kConstrained;
          res.lambda = hint;
          res.feasible = best;
          return res;
        }
        probe(hint * (1.0 - kStep));
      }
    }
  }
  PurePolicy p0;
  if (!have_lo) {
    p0 = respond(0.0, false);
    res.lower_bound = use_hint ? std::max(res.lower_bound, dual(p0, 0.0)) : dual(p0, 0.0);
    if (p0.value.risk <= delta + kRiskTol) {
      res.status = LagrangianStatus::kUnconstrained;
      res.lower_bound = dual(p0, 0.0);
      res.feasible = std::move(p0);
      return res;
    }
    if (res.min_risk.value.risk > delta + kRiskTol) {
      res.status = LagrangianStatus::kInfeasible;
      res.feasible = res.min_risk;
      return res;
    }
  }
  res.status = LagrangianStatus::kConstrained;
  if (!have_lo && !use_hint) {
    // Bracket: risk(lo) > delta >= risk(hi). The tightest bracket among the cached responses
    // (a risk that does not increase with lambda).
    const PurePolicy* cached_lo = &p0;
    const PurePolicy* cached_hi = nullptr;
    if (cache)
      for (const auto& [l, p] : cache->safe) {
        if (p.value.risk > delta && l > lo) {
          lo = l;
          cached_lo = &p;
        } else if (p.value.risk <= delta && l < hi) {
          hi = l;
          cached_hi = &p;
        }
      }
    if (hi <= lo) {  // rounding broke the monotonicity: start from scratch
      lo = 0.0;
      hi = std::numeric_limits<double>::infinity();
      cached_lo = &p0;
      cached_hi = nullptr;
    }
    plo = *cached_lo;
    res.lower_bound = std::max(res.lower_bound, dual(plo, lo));
    if (cached_hi) {
      phi = *cached_hi;
      res.lower_bound = std::max(res.lower_bound, dual(phi, hi));
    }
  } else if (!have_lo) {
    plo = std::move(p0);  // lo = 0
  }
  // The dual g(lambda) = min_pi T + lambda (R - delta) is concave and piecewise linear; each
  // pure policy is one of its lines. Intersect the lines of the two bracketing policies and ask
  // for the best response there: either it is no better than the intersection (both lines
  // support g at lambda*: done), or it is a new line that replaces one end. This converges in a
  // handful of passes to the exact breakpoint, where bisection needs ~40. With hi = infinity
  // the first intersection is with the min-risk policy's line; if hi is still infinite after
  // `max_open` of them, the search goes geometric (below).
  auto intersect = [&](int max_open) {
    for (int guard = 0; guard < 200; ++guard) {
      if (!std::isfinite(hi) && guard >= max_open) return;
      const double slope_lo = plo.value.risk - delta;  // > 0
      const double slope_hi = phi.value.risk - delta;  // <= 0
      const double lx = (phi.value.expected_time_s - plo.value.expected_time_s) / (slope_lo - slope_hi);
      if (!(lx > lo && lx < hi)) return;  // numerically converged
      const double gx = plo.value.expected_time_s + lx * slope_lo;
      PurePolicy p = respond(lx, false);
      const double gp = dual(p, lx);
      res.lower_bound = std::max(res.lower_bound, gp);
      if (gp >= gx - rel_tol * std::abs(gx)) {
        hi = lx;  // lambda* found; keep the bracketing pair (both optimal at lx)
        response_at_hi = std::move(p);
        return;
      }
      if (p.value.risk > delta) {
        lo = lx;
        plo = std::move(p);
      } else {
        hi = lx;
        phi = std::move(p);
      }
    }
  };
  if (!response_at_hi) intersect(8);
  if (!std::isfinite(hi)) {  // geometric search from lo
    hi = lo > 0.0 ? 16.0 * lo : 1.0;
    phi = respond(hi, false);
    while (phi.value.risk > delta) {
      res.lower_bound = std::max(res.lower_bound, dual(phi, hi));
      lo = hi;
      plo = std::move(phi);
      hi *= 16.0;
      if (hi > 1e18) {  // no finite multiplier reaches delta: the min-risk policy does
        phi = res.min_risk;
        hi = std::numeric_limits<double>::infinity();
        break;
      }
      phi = respond(hi, false);
    }
    if (std::isfinite(hi)) {
      res.lower_bound = std::max(res.lower_bound, dual(phi, hi));
      intersect(0);
    }
  }
  // When no finite multiplier reaches delta (the min-risk policy is the only feasible one, e.g.
  // delta = 0), lambda is the largest multiplier tried: finite, so a policy file can hold it.
  res.lambda = std::isfinite(hi) ? hi : lo;
  // The bracketing pair is optimal at lambda* where it goes, but not necessarily in states it
  // (almost) never reaches; as the LP's warm basis it is then primal optimal but not dual
  // feasible, and CLP pivots degenerately to repair it (seconds on the default grid). The
  // policies of least and most risk among those optimal at lambda* in *every* state are
  // preferred when they bracket delta; otherwise the unreached states get the best response.
  std::vector<std::uint8_t> repair;
  if (std::isfinite(hi)) {
    PurePolicy safe = response_at_hi ? std::move(*response_at_hi) : phi;
    PurePolicy risky = risky_at_hi ? std::move(*risky_at_hi) : respond(hi, true);
    if (safe.value.risk <= delta + kRiskTol && risky.value.risk > delta) {
      phi = std::move(safe);
      plo = std::move(risky);
    } else {
      repair = std::move(safe.action);
    }
  }
  // Walk from the feasible to the infeasible policy, switching the states where they differ in
  // index order; bisect for the switch at which the risk crosses delta. Each state is visited at
  // most once (the model is acyclic), so the risk is linear in the probability of that switch.
  std::vector<int> diff;
  for (int s = 0; s < m.state_count(); ++s)
    if (phi.action[static_cast<std::size_t>(s)] != plo.action[static_cast<std::size_t>(s)]) diff.push_back(s);
  auto switched = [&](std::size_t count) {
    std::vector<std::uint8_t> a = phi.action;
    for (std::size_t i = 0; i < count; ++i) a[static_cast<std::size_t>(diff[i])] = plo.action[static_cast<std::size_t>(diff[i])];
    return a;
  };
  std::size_t lo_n = 0;
  std::size_t hi_n = diff.size();
  PolicyValue v_lo = phi.value;
  PolicyValue v_hi = plo.value;
  if (diff.size() > 1)
    common::progress_begin(progress, "lagrangian: mixing state", std::ceil(std::log2(static_cast<double>(diff.size()))),
                           "forward passes");
  while (hi_n - lo_n > 1) {
    const std::size_t mid = (lo_n + hi_n) / 2;
    common::progress_add(progress, 1.0);
    const PolicyValue v = evaluate(m, switched(mid));
    if (v.risk <= delta) {
      lo_n = mid;
      v_lo = v;
    } else {
      hi_n = mid;
      v_hi = v;
    }
  }
  if (!diff.empty()) {
    auto& mx = res.mixed;
    mx.base = switched(lo_n);
    mx.mix_state = diff[lo_n];
    mx.mix_action = plo.action[static_cast<std::size_t>(mx.mix_state)];
    mx.theta = v_hi.risk > v_lo.risk ? std::clamp((delta - v_lo.risk) / (v_hi.risk - v_lo.risk), 0.0, 1.0) : 0.0;
    mx.value.risk = v_lo.risk + mx.theta * (v_hi.risk - v_lo.risk);
    mx.value.expected_time_s = v_lo.expected_time_s + mx.theta * (v_hi.expected_time_s - v_lo.expected_time_s);
    mx.value.expected_rendezvous =
        v_lo.expected_rendezvous + mx.theta * (v_hi.expected_rendezvous - v_lo.expected_rendezvous);
    if (!repair.empty()) {  // states the mixed policy never reaches take the best response
      const auto reached = reached_states(m, mx.base, mx.mix_state, mx.mix_action);
      for (std::size_t s = 0; s < reached.size(); ++s)
        if (!reached[s]) mx.base[s] = repair[s];
    }
  }
  res.feasible = std::move(phi);
  res.infeasible = std::move(plo);
  return res;
}

}  // namespace rdv::planner
