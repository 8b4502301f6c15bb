#include "rdv/mission/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "rdv/common/error.hpp"
#include "rdv/common/streams.hpp"

namespace rdv::mission {

using planner::Decision;
using planner::is_best_range;
using planner::is_rendezvous;
using planner::to_string;

using nlohmann::json;

TrialResult simulate_trial(const Decider& decider, std::uint64_t seed, std::uint64_t trial, bool record_events) {
  const common::World& w = decider.world();
  const common::Scenario& sc = w.scenario;
  const int K = sc.legs();
  TrialResult r;
  r.trial = trial;
  double time = 0.0;
  double energy = sc.uav.battery_j;
  common::UgvState ugv = w.ugv_start();
  std::uint64_t j = 0;  // leg stream index

  auto fly = [&](const common::Vec2& from, const common::Vec2& to, double v, double e_before, DecisionEvent* ev) {
    const common::LegDraw draw = common::leg_draw(sc.energy, seed, trial, j);
    const common::LegFlight f = common::fly_leg(sc.energy, from, to, v, e_before, draw);
    if (ev) ev->legs.push_back({static_cast<int>(j), f});
    ++j;
    r.distance_m += f.flown_m;
    return f;
  };

  for (int k = 0; k < K; ++k) {
    DecisionEvent ev_storage;
    DecisionEvent* ev = record_events ? &ev_storage : nullptr;
    const double u = common::decision_uniform(seed, trial, k);
    const double level_u = common::level_uniform(seed, trial, k);
    const Decision d = decider.decide({k, energy, ugv, u, level_u});
    ++r.decisions;
    if (d.off_model) ++r.off_model;
    r.ugv_match_sum_m += d.ugv_match_m;
    if (ev) {
      ev->k = k;
      ev->time_s = time;
      ev->energy_j = energy;
      ev->ugv = ugv;
      ev->u = u;
      ev->level_u = level_u;
      ev->decision = d;
    }
    const double v = common::uav_speed(sc, is_best_range(d.action));
    const common::Vec2 a = sc.tour_point(k);
    const common::Vec2 a_next = sc.tour_point(k + 1);
    bool depleted = false;
    if (!is_rendezvous(d.action)) {
      const auto f = fly(a, a_next, v, energy, ev);
      if (f.depleted) {
        time += f.flown_s;
        depleted = true;
      } else {
        time += f.duration_s;
        energy = f.energy_after_j;
        ugv = w.patrol.advance(ugv, f.duration_s);
      }
    } else {
      if (!d.rendezvous) throw InputError("decider returned a rendezvous without a rendezvous point");
      const common::RendezvousPoint& rp = *d.rendezvous;
      ++r.rendezvous_count;
      const common::UgvDetour det = common::plan_detour(w, ugv, rp);
      if (ev) ev->detour = det;
      const auto f1 = fly(a, rp.xy, v, energy, ev);
      if (f1.depleted) {
        time += f1.flown_s;
        depleted = true;
      } else {
        // Land at p, wait for the meet time, recharge to full, fly p -> a' from a full battery.
        const double t_depart = time + det.depart_s;
        const auto f2 = fly(rp.xy, a_next, v, sc.uav.battery_j, ev);
        if (f2.depleted) {
          time = t_depart + f2.flown_s;
          depleted = true;
        } else {
          time = t_depart + f2.duration_s;
          energy = f2.energy_after_j;
          ugv = w.patrol.advance(det.after, f2.duration_s);
        }
      }
    }
    if (ev) {
      ev->end_time_s = time;
      r.events.push_back(std::move(ev_storage));
    }
    if (depleted) {
      r.outcome = TrialOutcome::kUavDepleted;
      r.depleted_at_k = k;
      r.total_time_s = time;
      r.final_energy_j = 0.0;
      return r;
    }
  }
  r.outcome = TrialOutcome::kCompleted;
  r.total_time_s = time;
  r.final_energy_j = energy;
  return r;
}

std::vector<TrialResult> simulate_batch(const Decider& decider, const BatchOptions& opt) {
  if (opt.trials < 0) throw InputError("trials must be >= 0");
  const int n = opt.trials;
  std::vector<TrialResult> out(static_cast<std::size_t>(n));
  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, std::max(1, n / 16)));
  constexpr int kChunk = 32;
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    try {
      for (;;) {
        const int begin = next.fetch_add(kChunk);
        if (begin >= n) return;
        const int end = std::min(n, begin + kChunk);
        for (int i = begin; i < end; ++i)
          out[static_cast<std::size_t>(i)] =
              simulate_trial(decider, opt.seed, opt.first_trial + static_cast<std::uint64_t>(i));
        done.fetch_add(end - begin);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next.store(n);
    }
  };
  std::vector<std::thread> pool;
  if (opt.progress) {
    // All workers in the pool; the calling thread only reports progress.
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (;;) {
      const int d = done.load();
      opt.progress(std::min(d, n), n);
      if (d >= n || next.load() >= n + kChunk * threads) break;
      bool any_running = false;
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        any_running = !error;
      }
      if (!any_running) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  } else {
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

json ugv_json(const common::UgvState& s, const common::World& w) {
  const auto& g = w.graph;
  const auto xy = g.position_xy(s.position);
  return {{"edge", {g.id(s.position.from), g.id(s.position.to)}},
          {"offset_m", s.position.offset_m},
          {"heading_task", s.heading_task},
          {"x", xy.x},
          {"y", xy.y}};
}

json to_json(const TrialResult& r, const common::World& w) {
  const auto& g = w.graph;
  json events = json::array();
  for (const auto& e : r.events) {
    const auto& d = e.decision;
    json state = {{"k", d.k},
                  {"battery_level", d.battery_level},
                  {"state", d.state},
                  {"ugv_g", d.ugv_g},
                  {"ugv_match_m", d.ugv_match_m}};
    json legs = json::array();
    for (const auto& l : e.legs)
      legs.push_back({{"j", l.j},
                      {"from", {l.flight.from.x, l.flight.from.y}},
                      {"to", {l.flight.to.x, l.flight.to.y}},
                      {"length_m", l.flight.length_m},
                      {"speed_mps", l.flight.speed_mps},
                      {"energy_j", l.flight.energy_j},
                      {"energy_before_j", l.flight.energy_before_j},
                      {"depleted", l.flight.depleted},
                      {"flown_m", l.flight.flown_m},
                      {"flown_s", l.flight.flown_s}});
    json ev = {{"type", "decision"},
               {"k", e.k},
               {"time_s", e.time_s},
               {"energy_j", e.energy_j},
               {"soc", e.energy_j / w.scenario.uav.battery_j},
               {"ugv", ugv_json(e.ugv, w)},
               {"u", e.u},
               {"level_u", e.level_u},
               {"action", to_string(d.action)},
               {"probabilities", d.probabilities},
               {"off_model", d.off_model},
               {"state", state},
               {"legs", legs},
               {"end_time_s", e.end_time_s},
               {"rendezvous", nullptr}};
    if (d.rendezvous && e.detour) {
      const auto& rp = *d.rendezvous;
      const auto& det = *e.detour;
      json path = json::array();
      for (int n : rp.ugv_path) path.push_back(g.id(n));
      ev["rendezvous"] = {{"node", g.id(rp.node)},
                          {"x", rp.xy.x},
                          {"y", rp.xy.y},
                          {"uav_flight_m", rp.uav_flight_m},
                          {"ugv_drive_m", rp.ugv_drive_m},
                          {"ugv_arrive_s", det.arrive_s},
                          {"meet_after_s", rp.meet_after_s},
                          {"recharge_s", w.scenario.recharge_s},
                          {"depart_after_s", det.depart_s},
                          {"return_flight_m", rp.return_flight_m},
                          {"return_s", rp.return_s},
                          {"ugv_path", path}};
    }
    events.push_back(std::move(ev));
  }
  json out = {{"trial", r.trial},
              {"outcome", to_string(r.outcome)},
              {"total_time_s", r.total_time_s},
              {"distance_m", r.distance_m},
              {"rendezvous_count", r.rendezvous_count},
              {"decisions", r.decisions},
              {"off_model_decisions", r.off_model},
              {"final_energy_j", r.final_energy_j},
              {"events", events}};
  if (r.outcome == TrialOutcome::kUavDepleted) out["depleted_at_k"] = r.depleted_at_k;
  return out;
}

}  // namespace rdv::mission
