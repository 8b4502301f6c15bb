#include "rdv/planner/lagrangian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rdv::planner {

const char* to_string(LagrangianStatus s) {
  switch (s) {
    case LagrangianStatus::kUnconstrained: return "unconstrained";
    case LagrangianStatus::kConstrained: return "constrained";
    case LagrangianStatus::kInfeasible: return "infeasible";
  }
  return "?";
}

PolicyValue evaluate(const Cmdp& m, const StochasticPolicy& probs, std::vector<double>* occupancy) {
  const int n = m.state_count();
  std::vector<double> x(static_cast<std::size_t>(n), 0.0);
  x[static_cast<std::size_t>(m.initial_state())] = 1.0;
  PolicyValue v;
  for (int s = 0; s < n; ++s) {
    const double xs = x[static_cast<std::size_t>(s)];
    if (xs == 0.0) continue;
    for (int a = 0; a < kNumActions; ++a) {
      const double pa = probs[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)];
      if (pa == 0.0) continue;
      const double y = xs * pa;
      const std::size_t c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      v.risk += y * m.p_fail[c];
      v.expected_time_s += y * m.cost[c];
      if (is_rendezvous(static_cast<Action>(a))) v.expected_rendezvous += y;
      for (auto i = m.succ_begin[c]; i < m.succ_begin[c + 1]; ++i)
        x[static_cast<std::size_t>(m.succ_state[static_cast<std::size_t>(i)])] += y * m.succ_prob[static_cast<std::size_t>(i)];
    }
  }
  if (occupancy) *occupancy = std::move(x);
  return v;
}

PolicyValue evaluate(const Cmdp& m, const std::vector<std::uint8_t>& actions) {
  StochasticPolicy probs(actions.size(), std::array<double, kNumActions>{});
  for (std::size_t s = 0; s < actions.size(); ++s) probs[s][actions[s]] = 1.0;
  return evaluate(m, probs);
}

namespace {

/// Backward pass choosing, per state, the action minimizing `better`'s order over
/// (time-to-go, risk-to-go) pairs; returns the policy and its value at s0.
template <class Less>
PurePolicy backward(const Cmdp& m, Less less) {
  const int n = m.state_count();
  std::vector<double> t(static_cast<std::size_t>(n)), r(static_cast<std::size_t>(n)), q(static_cast<std::size_t>(n));
  PurePolicy pol;
  pol.action.assign(static_cast<std::size_t>(n), 0);
  for (int s = n - 1; s >= 0; --s) {
    double best_t = 0.0;
    double best_r = 0.0;
    double best_q = 0.0;
    int best_a = -1;
    for (int a = 0; a < kNumActions; ++a) {
      const std::size_t c = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      double ta = m.cost[c];
      double ra = m.p_fail[c];
      double qa = is_rendezvous(static_cast<Action>(a)) ? 1.0 : 0.0;
      for (auto i = m.succ_begin[c]; i < m.succ_begin[c + 1]; ++i) {
        const auto s2 = static_cast<std::size_t>(m.succ_state[static_cast<std::size_t>(i)]);
        const double p = m.succ_prob[static_cast<std::size_t>(i)];
        ta += p * t[s2];
        ra += p * r[s2];
        qa += p * q[s2];
      }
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
  pol.value = {r[0], t[0], q[0]};
  return pol;
}

}  // namespace

PurePolicy best_response(const Cmdp& m, double lambda) {
  return backward(m, [lambda](double ta, double ra, double tb, double rb) {
    const double qa = ta + lambda * ra;
    const double qb = tb + lambda * rb;
    const double tol = 1e-12 * std::max(std::abs(qa), std::abs(qb));
    if (qa < qb - tol) return true;
    if (qa > qb + tol) return false;
    return ra < rb;
  });
}

PurePolicy min_risk_policy(const Cmdp& m) {
  return backward(m, [](double ta, double ra, double tb, double rb) {
    constexpr double kTol = 1e-15;
    if (ra < rb - kTol) return true;
    if (ra > rb + kTol) return false;
    return ta < tb;
  });
}

LagrangianResult solve_lagrangian(const Cmdp& m, double delta, double rel_tol) {
  LagrangianResult res;
  auto dual = [delta](const PurePolicy& p, double lambda) {
    return p.value.expected_time_s + lambda * (p.value.risk - delta);
  };
  res.min_risk = min_risk_policy(m);
  ++res.iterations;
  PurePolicy p0 = best_response(m, 0.0);
  ++res.iterations;
  res.lower_bound = dual(p0, 0.0);
  if (p0.value.risk <= delta) {
    res.status = LagrangianStatus::kUnconstrained;
    res.feasible = std::move(p0);
    return res;
  }
  if (res.min_risk.value.risk > delta) {
    res.status = LagrangianStatus::kInfeasible;
    res.feasible = res.min_risk;
    return res;
  }
  res.status = LagrangianStatus::kConstrained;
  // Bracket: risk(lo) > delta >= risk(hi).
  double lo = 0.0;
  PurePolicy plo = std::move(p0);
  double hi = 1.0;
  PurePolicy phi = best_response(m, hi);
  ++res.iterations;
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
    phi = best_response(m, hi);
    ++res.iterations;
  }
  if (std::isfinite(hi)) {
    res.lower_bound = std::max(res.lower_bound, dual(phi, hi));
    while (hi - lo > rel_tol * hi) {
      const double mid = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
      const double mid2 = (hi - lo < 1e-3 * hi) ? 0.5 * (lo + hi) : mid;
      PurePolicy p = best_response(m, mid2);
      ++res.iterations;
      res.lower_bound = std::max(res.lower_bound, dual(p, mid2));
      if (p.value.risk > delta) {
        lo = mid2;
        plo = std::move(p);
      } else {
        hi = mid2;
        phi = std::move(p);
      }
    }
  }
  res.lambda = hi;
  res.feasible = std::move(phi);
  res.infeasible = std::move(plo);
  return res;
}

}  // namespace rdv::planner
