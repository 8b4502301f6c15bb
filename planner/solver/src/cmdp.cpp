#include "rdv/planner/cmdp.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <thread>
#include <tuple>

#include "rdv/common/error.hpp"
#include "rdv/common/rendezvous.hpp"

namespace rdv::planner {

using common::RoadPosition;
using common::UgvState;

Discretization discretization_of(const common::Scenario& s) {
  return {s.planning.battery_levels, s.planning.ugv_position_resolution_m, s.planning.ugv_position_model,
          s.planning.battery_rounding};
}

int BatteryGrid::level_of(double energy_j) const {
  if (!(energy_j > 0.0)) return 0;
  const double x = energy_j * (levels - 1) / capacity_j;
  if (x >= levels - 1) return levels - 1;
  return static_cast<int>(std::floor(x));
}

namespace {

constexpr double kMinProb = Cmdp::kMinProb;

/// The drops d_min + i (i indexes p) a leg may cost from some starting levels.
struct DropRow {
  int d_min = 0;
  std::vector<double> p;  ///< p[i] = P(drop = d_min + i)
  double p_min = 0.0;     ///< the smallest p[i]
};

/// Distribution of the number of levels a leg costs, and the failure probability per starting
/// level b. x = e / step is the leg's energy in steps, F its cdf, G(t) = int_0^t F.
///  - floor: drop d = ceil(x), P(d) = F(d) - F(d-1); failure 1 - F(b).
///  - interpolate: level b - d gets E[max(0, 1 - |x - d|)] = G(d+1) - 2 G(d) + G(d-1), except
///    level 0, which only gets the part with x <= b; failure 1 - F(b).
///  - cell: level b < B-1 holds an energy uniform in [b, b+1) steps, so the drop is
///    ceil(x - U) with P(d) = G(d+1) - 2 G(d) + G(d-1) and failure 1 - (G(b+1) - G(b)); the
///    full level B-1 is the point B-1 and uses the floor row.
/// Negligible tails are folded conservatively (see kMinProb).
struct DropKernel {
  DropRow row;  ///< every starting level, except the full one in cell mode
  DropRow top;  ///< the full level B-1
  std::vector<double> fail;    ///< per starting level b
  std::vector<double> level0;  ///< interpolation: P(level 0 | start b) (a drop of b levels is only partly level 0)

  const DropRow& row_of(int b) const { return b + 1 == static_cast<int>(fail.size()) ? top : row; }

  /// Probability of landing on level j = b - d (d = d_min + i of row_of(b)).
  double prob(std::size_t i, int b, int j) const {
    return (j == 0 && !level0.empty()) ? level0[static_cast<std::size_t>(b)] : row_of(b).p[i];
  }

  DropKernel(const common::PowerDistribution& dist, double length_m, const BatteryGrid& grid,
             common::BatteryRounding rounding) {
    const int B = grid.levels;
    const double step = grid.step_j();
    const bool cell = rounding == common::BatteryRounding::kCell;
    const double scale = length_m / (step * dist.speed_mps());
    auto G = [&](double t) { return t <= 0.0 ? 0.0 : scale * dist.cdf_integral(t / scale); };
    fail.resize(static_cast<std::size_t>(B));
    for (int b = 0; b < B; ++b) {
      const double f = (cell && b + 1 < B && length_m > 0.0) ? 1.0 - (G(b + 1.0) - G(b))
                                                              : 1.0 - dist.energy_cdf(length_m, b * step);
      fail[static_cast<std::size_t>(b)] = f < kMinProb ? 0.0 : f;  // numerical zero (see kMinProb)
    }
    if (length_m <= 0.0) {
      row.p = {1.0};
      row.p_min = 1.0;
      top = row;
      return;
    }
    const double e_hi = dist.support_hi_w() * length_m / dist.speed_mps();
    const int d_max = std::min(B - 1, static_cast<int>(std::ceil(e_hi / step)) + 1);
    std::vector<double> floor_drops, hat_drops;
    if (rounding != common::BatteryRounding::kInterpolate) {
      double prev = 0.0;
      for (int d = 0; d <= d_max; ++d) {
        const double cur = dist.energy_cdf(length_m, d * step);
        floor_drops.push_back(cur - prev);
        prev = cur;
      }
    }
    if (rounding != common::BatteryRounding::kFloor)
      for (int d = 0; d <= d_max; ++d) hat_drops.push_back(std::max(0.0, G(d + 1.0) - 2.0 * G(d) + G(d - 1.0)));
    if (rounding == common::BatteryRounding::kInterpolate) {
      level0.resize(static_cast<std::size_t>(B));
      for (int b = 0; b < B; ++b)
        level0[static_cast<std::size_t>(b)] = std::max(0.0, dist.energy_cdf(length_m, b * step) - G(b) + G(b - 1.0));
    }
    switch (rounding) {
      case common::BatteryRounding::kFloor: row = fold(std::move(floor_drops), 0, B - 1, d_max); top = row; break;
      case common::BatteryRounding::kInterpolate: row = fold(std::move(hat_drops), 0, B - 1, d_max); top = row; break;
      case common::BatteryRounding::kCell:
        row = fold(std::move(hat_drops), 0, B - 2, d_max);
        top = fold(std::move(floor_drops), B - 1, B - 1, d_max);
        break;
    }
  }

 private:
  /// Folds the negligible drops of `all` (indexed by d) for the starting levels [b_lo, b_hi]:
  /// drops below the first kept one join it (more energy spent), drops beyond the last kept
  /// one count as failure.
  DropRow fold(std::vector<double> all, int b_lo, int b_hi, int d_max) {
    DropRow r;
    int first = 0;
    const int n = static_cast<int>(all.size());
    while (first < n && all[static_cast<std::size_t>(first)] < kMinProb) ++first;
    if (first == n) {  // no drop within the battery has mass: always fails
      for (int b = b_lo; b <= b_hi; ++b) fail[static_cast<std::size_t>(b)] = 1.0;
      level0.clear();
      return r;
    }
    int last = n - 1;
    while (all[static_cast<std::size_t>(last)] < kMinProb) --last;
    for (int d = 0; d < first; ++d) all[static_cast<std::size_t>(first)] += all[static_cast<std::size_t>(d)];
    double tail = 0.0;  // mass of folded drops d in (last, b]: counted as failure from level b
    for (int b = 0; b <= b_hi; ++b) {
      if (b > last && b <= d_max) tail += level0.empty() ? all[static_cast<std::size_t>(b)] : level0[static_cast<std::size_t>(b)];
      if (b < b_lo) continue;
      const double f = std::min(1.0, fail[static_cast<std::size_t>(b)] + tail);
      fail[static_cast<std::size_t>(b)] = f < kMinProb ? 0.0 : f;
    }
    r.d_min = first;
    r.p.assign(all.begin() + first, all.begin() + last + 1);
    r.p_min = *std::min_element(r.p.begin(), r.p.end());
    return r;
  }
};

using UgvKey = std::tuple<int, int, long long, int>;

/// Candidate UGV states of the next epoch, merged by quantized key.
class UgvCandidates {
 public:
  UgvCandidates(const common::World& w, const Discretization& d) : w_(w), d_(d) {}

  UgvState canonical(UgvState s) const {
    s = w_.patrol.normalize(s);
    if (d_.ugv_model == common::UgvPositionModel::kSnapToNode && !s.position.at_node()) {
      const double len = w_.graph.edge_length(s.position.from, s.position.to);
      s.position = RoadPosition::at(s.position.offset_m <= 0.5 * len ? s.position.from : s.position.to);
      s = w_.patrol.normalize(s);
    }
    return s;
  }

  UgvKey key(const UgvState& s) const {
    const auto& p = s.position;
    if (p.at_node()) return {p.from, -1, 0, s.heading_task};
    if (p.from < p.to) return {p.from, p.to, std::llround(p.offset_m / d_.ugv_resolution_m), s.heading_task};
    const double len = w_.graph.edge_length(p.from, p.to);
    return {p.to, p.from, std::llround((len - p.offset_m) / d_.ugv_resolution_m), s.heading_task};
  }

  /// Local index of canonical state `s` among the candidates (the first state seen with a key
  /// represents it).
  int intern_canonical(const UgvState& s) {
    auto [it, inserted] = index_.emplace(key(s), static_cast<int>(states_.size()));
    if (inserted) states_.push_back(s);
    return it->second;
  }
  const std::vector<UgvState>& states() const { return states_; }
  void clear() {
    index_.clear();
    states_.clear();
  }

 private:
  const common::World& w_;
  const Discretization& d_;
  std::map<UgvKey, int> index_;
  std::vector<UgvState> states_;
};

struct RdvKernel {
  DropKernel leg1;
  DropKernel leg2;
  std::int32_t id;  ///< the kernel of leg2 from a full battery in Cmdp::kernels
};

}  // namespace

Cmdp build_cmdp(std::shared_ptr<const common::World> world, const Discretization& disc, const ModelStart& start,
                common::Progress* progress, double progress_states) {
  if (!world) throw InputError("build_cmdp: no scenario");
  if (disc.battery_levels < 2) throw InputError("battery levels must be >= 2");
  if (!(disc.ugv_resolution_m > 0.0)) throw InputError("UGV position resolution must be > 0");
  const auto& sc = world->scenario;
  Cmdp m;
  m.world = world;
  m.disc = disc;
  m.battery = {disc.battery_levels, sc.uav.battery_j};
  m.legs = sc.legs();
  m.lambda_hint = start.lambda_hint;
  const int B = disc.battery_levels;
  const int K = m.legs;
  if (start.k < 0 || start.k >= K) throw InputError("model start: k outside the decision points [0, " + std::to_string(K) + ")");
  if (start.battery_level < -1 || start.battery_level >= B) throw InputError("model start: battery level outside [0, B-1]");
  const int k0 = start.k;
  const int b0 = start.battery_level < 0 ? B - 1 : start.battery_level;
  const std::array<double, 2> speeds{sc.uav.speed_be_mps, sc.uav.speed_br_mps};
  // The two speeds' distributions are independent quadratures (0.05 s each): one per core.
  auto power = start.power;
  if (!power) {
    auto br = std::async(std::launch::async, [&] { return common::PowerDistribution(sc.energy, speeds[1]); });
    power = std::make_shared<const std::array<common::PowerDistribution, 2>>(
        std::array<common::PowerDistribution, 2>{common::PowerDistribution(sc.energy, speeds[0]), br.get()});
  }
  const std::array<common::PowerDistribution, 2>& dists = *power;

  UgvCandidates cand(*world, disc);
  m.ugv.push_back({k0, cand.canonical(start.ugv ? *start.ugv : world->ugv_start())});
  m.layer_g_begin.assign(static_cast<std::size_t>(k0) + 1, 0);  // epochs before k0 are empty
  m.layer_g_begin.push_back(1);
  m.layer_state_begin = m.layer_g_begin;
  m.g_level_state_.assign(static_cast<std::size_t>(B), -1);
  m.g_level_state_[static_cast<std::size_t>(b0)] = 0;
  if (start.expected_states > 0) {
    const auto n = static_cast<std::size_t>(start.expected_states);
    m.state_g.reserve(n);
    m.state_b.reserve(n);
    m.cost.reserve(n * kNumActions);
    m.p_fail.reserve(n * kNumActions);
    m.col_kernel.reserve(n * kNumActions);
    m.col_scale.reserve(n * kNumActions);
  }
  m.state_g.push_back(0);
  m.state_b.push_back(b0);

  std::vector<char> reached;
  // Kernel ids: the forward legs of this epoch (the cell row and the full level's row), and
  // the return leg of each rendezvous (node, speed), from a full battery.
  auto add_kernel = [&m](const DropRow& row, const std::vector<double>& level0) {
    m.kernels.push_back({row.d_min, row.p, level0, row.p_min});
    return static_cast<std::int32_t>(m.kernels.size() - 1);
  };
  common::progress_begin(progress, "model", progress_states, "states");
  for (int k = k0; k < K; ++k) {
    const int g_begin = m.layer_g_begin[static_cast<std::size_t>(k)];
    const int g_end = m.layer_g_begin[static_cast<std::size_t>(k) + 1];
    const bool last = (k + 1 == K);
    const auto a = sc.tour_point(k);
    const auto a_next = sc.tour_point(k + 1);
    const double leg = start.known.flight_into_m(k, a, a_next);
    cand.clear();

    // Deterministic steps of every UGV state of this epoch; next_g holds candidate indices for now.
    // The energy of a leg scales with the known energy multiplier (energy_length_m; 1: the leg itself).
    const double leg_e = start.known.energy_length_m(leg);
    const std::array<DropKernel, 2> fwd{DropKernel(dists[0], leg_e, m.battery, disc.rounding),
                                        DropKernel(dists[1], leg_e, m.battery, disc.rounding)};
    std::array<std::array<std::int32_t, 2>, 2> fwd_id{};  // [speed][row, top]
    for (std::size_t sp = 0; sp < 2; ++sp) {
      fwd_id[sp][0] = add_kernel(fwd[sp].row, fwd[sp].level0);
      fwd_id[sp][1] = add_kernel(fwd[sp].top, fwd[sp].level0);
    }
    std::map<std::pair<int, int>, RdvKernel> rdv_kernels;  // (node, speed) -> kernels
    std::vector<const RdvKernel*> g_rdv;                    // per (g, speed) of this epoch
    std::vector<std::int32_t> g_rdv_id;
    // The UGV's part of each step (the rendezvous problems and the patrol's motion) is
    // independent per UGV state: computed on both cores, then the successors are interned in
    // UGV-state order, as one loop would (the candidates' numbering does not depend on threads).
    struct Step {
      std::array<UgvStep, kNumActions> steps;
      std::array<UgvState, kNumActions> next;  ///< canonical successors (unused when `last`)
    };
    std::vector<Step> work(static_cast<std::size_t>(g_end - g_begin));
    auto compute = [&](int w_begin, int w_end) {
      for (int g = g_begin + w_begin; g < g_begin + w_end; ++g) {
        auto& [steps, next] = work[static_cast<std::size_t>(g - g_begin)];
        const UgvState ug = m.ugv[static_cast<std::size_t>(g)].ugv;
        for (std::size_t sp = 0; sp < 2; ++sp) {
          UgvStep& f = steps[sp];
          f.duration_s = leg / speeds[sp];
          f.first_leg_m = leg;
          if (!last) next[sp] = cand.canonical(world->patrol.advance(ug, start.known.patrol_s(f.duration_s)));

          UgvStep& r = steps[2 + sp];
          const auto rp = start.known.return_through_task(
              k, common::solve_rendezvous(world->graph, a, a_next, ug.position, speeds[sp], sc.ugv.speed_mps),
              speeds[sp], a_next);
          r.duration_s = rp.meet_after_s + sc.recharge_s + rp.return_s;
          r.first_leg_m = rp.uav_flight_m;
          r.second_leg_m = rp.return_flight_m;
          r.rendezvous_node = rp.node;
          r.meet_after_s = rp.meet_after_s;
          if (!last) {
            const UgvState at_p = world->patrol.normalize({RoadPosition::at(rp.node), ug.heading_task});
            next[2 + sp] = cand.canonical(world->patrol.advance(at_p, start.known.patrol_s(rp.return_s)));
          }
        }
      }
    };
    constexpr int kMinParallel = 256;  // UGV states of an epoch worth a second thread
    const int n_work = g_end - g_begin;
    if (n_work < kMinParallel) {
      compute(0, n_work);
    } else {
      std::thread other(compute, n_work / 2, n_work);
      compute(0, n_work / 2);
      other.join();
    }
    for (auto& [steps, next] : work) {
      for (std::size_t sp = 0; sp < 2; ++sp) {
        UgvStep& r = steps[2 + sp];
        if (!last) {
          steps[sp].next_g = cand.intern_canonical(next[sp]);
          r.next_g = cand.intern_canonical(next[2 + sp]);
        }
        const auto kkey = std::make_pair(r.rendezvous_node, static_cast<int>(sp));
        auto it = rdv_kernels.find(kkey);
        if (it == rdv_kernels.end())
          it = rdv_kernels
                   .emplace(kkey, RdvKernel{DropKernel(dists[sp], start.known.energy_length_m(r.first_leg_m), m.battery,
                                                       disc.rounding),
                                            DropKernel(dists[sp], start.known.energy_length_m(r.second_leg_m), m.battery,
                                                       disc.rounding),
                                            -1})
                   .first;
        if (it->second.id < 0) it->second.id = add_kernel(it->second.leg2.row_of(B - 1), it->second.leg2.level0);
        g_rdv.push_back(&it->second);
      }
      m.ugv_steps.push_back(steps);
    }

    // Columns of this epoch: failure, kernel, scale; the (candidate, level) pairs they reach.
    const int s_begin = m.layer_state_begin[static_cast<std::size_t>(k)];
    const int s_end = m.layer_state_begin[static_cast<std::size_t>(k) + 1];
    reached.assign(cand.states().size() * static_cast<std::size_t>(B), 0);
    // Marks the levels column c reaches in candidate next_g, folds the negligible ones into its
    // failure (conservative), and counts its transitions.
    auto reach = [&](const DropKernel& kern, int from, double scale, int next_g, double& fail) {
      const DropRow& row = kern.row_of(from);
      char* mark = reached.data() + static_cast<std::size_t>(next_g) * B;
      const int j0 = from - row.d_min;
      if (kern.level0.empty() && !row.p.empty() && scale * row.p_min >= kMinProb) {  // nothing to fold
        const int len = std::max(0, std::min(static_cast<int>(row.p.size()), j0 + 1));
        std::fill_n(mark + (j0 - len + 1), len, 1);
        return static_cast<std::int64_t>(len);
      }
      std::int64_t n = 0;
      for (std::size_t i = 0; i < row.p.size(); ++i) {
        const int j = from - (row.d_min + static_cast<int>(i));
        if (j < 0) break;
        const double pj = scale * kern.prob(i, from, j);
        if (pj < kMinProb) {  // negligible: count it as failure (conservative)
          fail += pj;
          continue;
        }
        mark[j] = 1;
        ++n;
      }
      return n;
    };
    for (int s = s_begin; s < s_end; ++s) {
      if (progress && (s - s_begin) % 4096 == 4095) progress->set(s + 1);
      const int g = m.state_g[static_cast<std::size_t>(s)];
      const int b = m.state_b[static_cast<std::size_t>(s)];
      const auto& steps = m.ugv_steps[static_cast<std::size_t>(g)];
      for (int ai = 0; ai < kNumActions; ++ai) {
        const UgvStep& st = steps[static_cast<std::size_t>(ai)];
        const auto sp = static_cast<std::size_t>(ai % 2);
        m.cost.push_back(st.duration_s);
        double fail = 0.0;
        std::int32_t kid = -1;
        double scale = 1.0;
        std::int64_t n = 0;
        if (ai < 2) {
          const DropKernel& kern = fwd[sp];
          fail = kern.fail[static_cast<std::size_t>(b)];
          if (!last) {
            kid = fwd_id[sp][b == B - 1 ? 1 : 0];
            n = reach(kern, b, 1.0, st.next_g, fail);
          }
        } else {
          const RdvKernel& kern = *g_rdv[static_cast<std::size_t>(g - g_begin) * 2 + sp];
          const double f1 = kern.leg1.fail[static_cast<std::size_t>(b)];
          const double ok1 = 1.0 - f1;
          fail = f1 + ok1 * kern.leg2.fail[static_cast<std::size_t>(B - 1)];
          if (!last && ok1 > 0.0) {
            kid = kern.id;
            scale = ok1;
            n = reach(kern.leg2, B - 1, ok1, st.next_g, fail);
          }
        }
        m.p_fail.push_back(fail);
        m.col_kernel.push_back(n > 0 ? kid : -1);
        m.col_scale.push_back(scale);
        m.transitions_ += n;
      }
    }

    // Keep the candidates some state reaches; number them and their states.
    const auto n_cand = cand.states().size();
    std::vector<int> global(n_cand, -1);
    for (std::size_t c = 0; c < n_cand; ++c) {
      if (std::find(reached.begin() + static_cast<std::ptrdiff_t>(c * B),
                    reached.begin() + static_cast<std::ptrdiff_t>((c + 1) * B), 1) ==
          reached.begin() + static_cast<std::ptrdiff_t>((c + 1) * B))
        continue;
      global[c] = static_cast<int>(m.ugv.size());
      m.ugv.push_back({k + 1, cand.states()[c]});
    }
    m.g_level_state_.resize(m.ugv.size() * static_cast<std::size_t>(B), -1);
    for (std::size_t c = 0; c < n_cand; ++c) {
      if (global[c] < 0) continue;
      for (int b = 0; b < B; ++b)
        if (reached[c * static_cast<std::size_t>(B) + b]) {
          m.g_level_state_[static_cast<std::size_t>(global[c]) * B + b] = static_cast<std::int32_t>(m.state_g.size());
          m.state_g.push_back(global[c]);
          m.state_b.push_back(b);
        }
    }
    for (int g = g_begin; g < g_end; ++g)
      for (auto& st : m.ugv_steps[static_cast<std::size_t>(g)])
        if (st.next_g >= 0) st.next_g = global[static_cast<std::size_t>(st.next_g)];
    m.layer_g_begin.push_back(static_cast<int>(m.ugv.size()));
    m.layer_state_begin.push_back(m.state_count());
    common::progress_set(progress, s_end);
  }
  common::progress_end(progress);
  return m;
}

}  // namespace rdv::planner
