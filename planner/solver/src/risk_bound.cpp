#include "rdv/planner/risk_bound.hpp"

#include <algorithm>
#include <array>

namespace rdv::planner {

namespace {

/// Risk-to-go of every column under `probs` (one backward pass; states are in topological order).
std::vector<double> column_risk_to_go(const Cmdp& m, const StochasticPolicy& probs) {
  const auto n = static_cast<std::size_t>(m.state_count());
  std::vector<double> state_risk(n, 0.0);
  std::vector<double> col(n * kNumActions, 0.0);
  for (std::size_t s = n; s-- > 0;) {
    double r = 0.0;
    for (std::size_t a = 0; a < kNumActions; ++a) {
      const std::size_t c = s * kNumActions + a;
      double ra = m.p_fail[c];
      m.for_each_successor(static_cast<std::int64_t>(c),
                           [&](std::int32_t t, double p) { ra += p * state_risk[static_cast<std::size_t>(t)]; });
      col[c] = ra;
      r += probs[s][a] * ra;
    }
    state_risk[s] = r;
  }
  return col;
}

}  // namespace

namespace {

/// Where the excess can go: in each reached state, mass from the riskier actions to one safer
/// action, and the risk that moving all of it would take off.
struct Shift {
  std::size_t s;
  std::size_t safe;
  double gain;  ///< risk reduction of moving all the state's mass to `safe`
};

/// The shifts of the randomized states (to their safest used action) or, with `pure`, of the
/// states that use one action only (to their min-risk action, where it is safer).
std::vector<Shift> shifts_of(const StochasticPolicy& probs, const std::vector<double>& x, const std::vector<double>& col,
                             const std::vector<std::uint8_t>& min_risk_action, bool pure) {
  std::vector<Shift> shifts;
  for (std::size_t s = 0; s < probs.size(); ++s) {
    if (x[s] <= 0.0) continue;
    int used = 0;
    std::size_t safe = 0;
    for (std::size_t a = 0; a < kNumActions; ++a)
      if (probs[s][a] > 0.0) {
        ++used;
        if (used == 1 || col[s * kNumActions + a] < col[s * kNumActions + safe]) safe = a;
      }
    if (pure) {
      if (used != 1) continue;
      safe = min_risk_action[s];
    } else if (used < 2) {
      continue;
    }
    double mean = 0.0;
    for (std::size_t a = 0; a < kNumActions; ++a) mean += probs[s][a] * col[s * kNumActions + a];
    const double gain = x[s] * (mean - col[s * kNumActions + safe]);
    if (gain > 0.0) shifts.push_back({s, safe, gain});
  }
  return shifts;
}

}  // namespace

PolicyValue enforce_risk_bound(const Cmdp& m, double delta, StochasticPolicy& probs,
                               const std::vector<std::uint8_t>& min_risk_action) {
  std::vector<double> x;
  PolicyValue v = evaluate(m, probs, &x);
  if (v.risk <= delta) return v;
  const StochasticPolicy original = probs;
  const auto col = column_risk_to_go(m, original);
  // First within the randomized states (the policy's own support); only when they cannot absorb
  // the excess (a pure policy whose risk is delta to rounding: delta computed by another pass)
  // from single-action states to their min-risk action, by the same exact amount, instead of
  // giving up the policy.
  for (const bool pure : {false, true}) {
    const auto shifts = shifts_of(original, x, col, min_risk_action, pure);
    double available = 0.0;
    for (const auto& sh : shifts) available += sh.gain;
    for (double margin = 1e-15; margin < 1e-3 && available > 0.0; margin *= 4.0) {
      const double need = (v.risk - delta) + margin * std::max(delta, 1e-300);
      const double share = std::min(1.0, need / available);  // the same share of every state's gain
      probs = original;
      for (const auto& sh : shifts) {
        auto& row = probs[sh.s];
        for (std::size_t a = 0; a < kNumActions; ++a)
          if (a != sh.safe) {
            const double moved = row[a] * share;
            row[a] -= moved;
            row[sh.safe] += moved;
          }
      }
      const PolicyValue w = evaluate(m, probs);
      if (w.risk <= delta) return w;
      if (share >= 1.0) break;
    }
  }
  for (std::size_t s = 0; s < probs.size(); ++s) {
    probs[s] = {};
    probs[s][min_risk_action[s]] = 1.0;
  }
  return evaluate(m, probs);
}

}  // namespace rdv::planner
