#include "rdv/planner/lp_checks.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "rdv/common/error.hpp"

namespace rdv::planner {

namespace {

[[noreturn]] void reject(const Cmdp& m, std::size_t column, const char* what, double value, const char* allowed) {
  const auto s = static_cast<std::size_t>(column / kNumActions);
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "the LP cannot be given to CLP: %s %.6g of action %s at tour point k = %d, battery level %d is %s "
                "(check the scenario's speeds, distances and recharge time, docs/scenario.md)",
                what, value, to_string(static_cast<Action>(column % kNumActions)),
                m.ugv[static_cast<std::size_t>(m.state_g[s])].k, m.state_b[s], allowed);
  throw InputError(buf);
}

}  // namespace

void check_lp_coefficients(const Cmdp& m) {
  for (std::size_t c = 0; c < m.cost.size(); ++c) {
    const double t = m.cost[c];
    if (!(t >= 0.0 && t <= kMaxLpCost)) reject(m, c, "the duration [s]", t, "outside [0, 1e15] s");
    const double f = m.p_fail[c];
    if (!(f >= 0.0 && f <= 1.0 + 1e-9)) reject(m, c, "the failure probability", f, "outside [0, 1]");
    m.for_each_successor(static_cast<std::int64_t>(c), [&](std::int32_t, double p) {
      if (!(p >= 0.0 && p <= 1.0 + 1e-9)) reject(m, c, "a transition probability", p, "outside [0, 1]");
    });
  }
}

}  // namespace rdv::planner
