#include "rdv/view/mission_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "rdv/common/action.hpp"

namespace rdv::view {

using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& where, const json& r, const std::string& what) {
  throw mission::mission_log::record_error(where, r, what);
}

}  // namespace

MissionView::MissionView(std::shared_ptr<const common::World> world) : world_(std::move(world)) {
  if (!world_) throw InputError("MissionView needs a scenario");
}

common::UgvState MissionView::ugv_state_of(const json& r, const std::string& where) const {
  const auto& sc = world_->scenario;
  const int from = sc.node_index(r["edge"][0].get<std::string>());
  const int to = sc.node_index(r["edge"][1].get<std::string>());
  if (from < 0 || to < 0) bad(where, r, "\"edge\": unknown road node");
  const int heading = r["heading_task"].get<int>();
  if (heading >= static_cast<int>(sc.ugv.task_nodes.size())) bad(where, r, "\"heading_task\": out of range");
  try {
    return {world_->graph.normalize({from, to, r["offset_m"].get<double>()}), heading};
  } catch (const Error& e) {
    bad(where, r, std::string("\"edge\": ") + e.what());
  }
}

void MissionView::see_time(double t_s, double wall_s) {
  latest_t_ = std::max(latest_t_, t_s);
  if (time_scale_ > 0.0) {
    const double origin = wall_s - t_s / time_scale_;
    origin_wall_s_ = origin_wall_s_ ? std::min(*origin_wall_s_, origin) : origin;
  }
}

void MissionView::add_decision(const json& r, const std::string& where) {
  const auto& sc = world_->scenario;
  Decision d;
  d.t_s = r["t_s"].get<double>();
  d.k = r["k"].get<int>();
  if (d.k >= sc.legs()) bad(where, r, "\"k\": outside the tour of " + std::to_string(sc.legs()) + " legs");
  if (!decisions_.empty()) {
    const Decision& last = decisions_.back();
    if (d.k <= last.k) return;  // a decision already held (a resumed planner logs it again)
    if (d.t_s < last.t_s) bad(where, r, "\"t_s\": before the previous decision");
  }
  const common::Action action = *common::action_from_name(r["action"].get<std::string>());  // checked by check_record
  d.rendezvous = common::is_rendezvous(action);
  d.speed_mps = common::uav_speed(sc, common::is_best_range(action));
  d.from = sc.tour_point(d.k);
  d.to = sc.tour_point(d.k + 1);
  const common::UgvState ugv = ugv_state_of(r["ugv"], where + ": \"ugv\"");
  if (d.rendezvous) {
    const json& j = r["rendezvous"];
    auto& rp = d.rp;
    rp.node = sc.node_index(j["node"].get<std::string>());
    if (rp.node < 0) bad(where, r, "\"rendezvous\": unknown road node \"" + j["node"].get<std::string>() + "\"");
    rp.xy = {j["x"].get<double>(), j["y"].get<double>()};
    rp.uav_flight_m = j["uav_flight_m"].get<double>();
    rp.ugv_drive_m = j["ugv_drive_m"].get<double>();
    rp.meet_after_s = j["meet_after_s"].get<double>();
    rp.return_flight_m = j["return_flight_m"].get<double>();
    rp.return_s = j["return_s"].get<double>();
    for (const json& n : j["ugv_path"]) {
      const int i = sc.node_index(n.get<std::string>());
      if (i < 0) bad(where, r, "\"rendezvous\": \"ugv_path\": unknown road node \"" + n.get<std::string>() + "\"");
      rp.ugv_path.push_back(i);
    }
    d.detour = common::plan_detour(*world_, ugv, rp);
  }
  ugv_anchors_.push_back({d.t_s, ugv});
  std::stable_sort(ugv_anchors_.begin(), ugv_anchors_.end(),
                   [](const UgvAnchor& a, const UgvAnchor& b) { return a.t_s < b.t_s; });
  d.record = r;
  decisions_.push_back(std::move(d));
}

void MissionView::ingest(const json& r, double wall_s) {
  const std::string where = "mission record " + std::to_string(records_.size() + 1);
  check_record(r, where);
  const std::string kind = r["kind"].get<std::string>();
  auto add_soc = [this](double t, double energy_j) {
    const double soc = std::clamp(energy_j / world_->scenario.uav.battery_j, 0.0, 1.0);
    soc_.insert(std::upper_bound(soc_.begin(), soc_.end(), std::make_pair(t, std::numeric_limits<double>::infinity())),
                {t, soc});
  };
  if (kind == "mission_announced") {
    take_announcement(r, where);
  } else if (kind == "decision_point") {
    see_time(r["t_s"].get<double>(), wall_s);
    add_soc(r["t_s"].get<double>(), r["energy_j"].get<double>());
  } else if (kind == "decision") {
    add_decision(r, where);
    see_time(r["t_s"].get<double>(), wall_s);
    add_soc(r["t_s"].get<double>(), r["energy_j"].get<double>());
  } else if (kind == "ugv_state") {
    const double t = r["t_s"].get<double>();
    const UgvAnchor a{t, ugv_state_of(r, where)};
    ugv_anchors_.insert(std::upper_bound(ugv_anchors_.begin(), ugv_anchors_.end(), t,
                                         [](double x, const UgvAnchor& b) { return x < b.t_s; }),
                        a);
    see_time(t, wall_s);
  } else if (kind == "uav_state") {
    see_time(r["t_s"].get<double>(), wall_s);
    add_soc(r["t_s"].get<double>(), r["energy_j"].get<double>());
  } else if (kind == "rendezvous_status") {
    see_time(r["t_s"].get<double>(), wall_s);
  } else if (kind == "outcome") {
    if (!outcome_) outcome_ = r;
    if (r.contains("total_time_s") && r["total_time_s"].is_number()) latest_t_ = std::max(latest_t_, r["total_time_s"].get<double>());
  }
  records_.push_back(r);
}

void MissionView::take_announcement(const json& r, const std::string& where) {
  if (r["scenario_hash"].get<std::string>() != world_->scenario.hash)
    bad(where, r, "the mission flies scenario hash " + r["scenario_hash"].get<std::string>() + ", not the --scenario given (" +
                      world_->scenario.hash + ")");
  announcement_ = r;
  time_scale_ = r["time_scale"].get<double>();
}

void MissionView::observe(const json& sample, double wall_s) {
  check_record(sample, "live sample");
  const std::string kind = sample["kind"].get<std::string>();
  if (kind == "mission_announced") {
    if (!announcement_) take_announcement(sample, "the mission announcement");
  } else if (kind == "uav_state") {
    last_uav_report_ = sample;
    see_time(sample["t_s"].get<double>(), wall_s);
  } else if (kind == "ugv_state") {
    last_ugv_report_ = sample;
    see_time(sample["t_s"].get<double>(), wall_s);
  }
}

std::optional<double> MissionView::end_time() const {
  if (!outcome_) return std::nullopt;
  if (outcome_->contains("total_time_s") && (*outcome_)["total_time_s"].is_number())
    return (*outcome_)["total_time_s"].get<double>();
  return latest_t_;
}

double MissionView::live_sim_time(double wall_s) const {
  double t = latest_t_;
  if (time_scale_ > 0.0 && origin_wall_s_) t = std::max(0.0, (wall_s - *origin_wall_s_) * time_scale_);
  if (const auto end = end_time()) t = std::min(t, *end);
  return t;
}

const MissionView::Decision* MissionView::decision_at(double t_s) const {
  auto it = std::upper_bound(decisions_.begin(), decisions_.end(), t_s,
                             [](double t, const Decision& d) { return t < d.t_s; });
  return it == decisions_.begin() ? nullptr : &*std::prev(it);
}

bool MissionView::pending_at(double t_s) const {
  if (finished()) return false;
  if (decisions_.empty()) return t_s > 0.0;
  const Decision& d = decisions_.back();
  const double leg_end = d.rendezvous ? d.t_s + d.detour.depart_s + d.rp.return_s
                                      : d.t_s + common::distance(d.from, d.to) / d.speed_mps;
  return t_s > leg_end;
}

Pose MissionView::uav_at(double t_s) const {
  const auto end = end_time();
  if (!end || t_s < *end) return uav_flight_at(t_s);
  Pose p = uav_flight_at(*end);  // the outcome: where the flight ended
  const std::string o = outcome_->value("outcome", "ended");
  p.phase = o == "completed" ? "completed" : o == "uav_depleted" ? "depleted" : o;
  return p;
}

Pose MissionView::uav_flight_at(double t_s) const {
  const auto& sc = world_->scenario;
  const Decision* d = decision_at(t_s);
  if (!d) return {sc.tour_point(0), "at_task_node"};
  const double dt = t_s - d->t_s;
  if (!d->rendezvous) {
    const double len = common::distance(d->from, d->to);
    const double f = len > 0.0 ? std::clamp(dt * d->speed_mps / len, 0.0, 1.0) : 1.0;
    return {common::lerp(d->from, d->to, f), f < 1.0 ? "flying" : "at_task_node"};
  }
  const auto& rp = d->rp;
  const double fly_s = rp.uav_flight_m / d->speed_mps;
  if (dt < fly_s) return {common::lerp(d->from, rp.xy, dt / fly_s), "to_rendezvous"};
  if (dt < rp.meet_after_s) return {rp.xy, "waiting"};
  if (dt < d->detour.depart_s) return {rp.xy, "charging"};
  const double back = dt - d->detour.depart_s;
  const double f = rp.return_s > 0.0 ? std::clamp(back / rp.return_s, 0.0, 1.0) : 1.0;
  return {common::lerp(rp.xy, d->to, f), f < 1.0 ? "returning" : "at_task_node"};
}

common::UgvState MissionView::ugv_road_state_at(double t_s, std::string* phase) const {
  // The detour in force (the last rendezvous decided at or before t) wins over reports made
  // during it; after it the UGV patrols from the latest report, or from the detour's end.
  const Decision* detour = nullptr;
  for (auto it = decisions_.rbegin(); it != decisions_.rend(); ++it)
    if (it->rendezvous && it->t_s <= t_s) {
      detour = &*it;
      break;
    }
  auto a = std::upper_bound(ugv_anchors_.begin(), ugv_anchors_.end(), t_s,
                            [](double t, const UgvAnchor& x) { return t < x.t_s; });
  const UgvAnchor* anchor = a == ugv_anchors_.begin() ? nullptr : &*std::prev(a);
  if (detour && (!anchor || anchor->t_s <= detour->t_s + detour->detour.depart_s)) {
    const double dt = t_s - detour->t_s;
    const auto& dd = detour->detour;
    *phase = dt < dd.arrive_s ? "detouring" : dt < dd.meet_s ? "waiting" : dt <= dd.depart_s ? "charging" : "patrolling";
    return common::detour_state_at(*world_, dd, dt);
  }
  *phase = "patrolling";
  if (anchor) return world_->patrol.advance(anchor->state, t_s - anchor->t_s);
  return world_->patrol.advance(world_->ugv_start(), std::max(0.0, t_s));
}

Pose MissionView::ugv_at(double t_s) const {
  if (const auto end = end_time()) t_s = std::min(t_s, *end);
  std::string phase;
  const auto s = ugv_road_state_at(t_s, &phase);
  return {world_->graph.position_xy(s.position), phase};
}

double MissionView::soc_at(double t_s) const {
  auto it = std::upper_bound(soc_.begin(), soc_.end(), std::make_pair(t_s, std::numeric_limits<double>::infinity()));
  double soc = it == soc_.begin() ? 1.0 : std::prev(it)->second;
  const double since = it == soc_.begin() ? 0.0 : std::prev(it)->first;
  if (const Decision* d = decision_at(t_s); d && d->rendezvous && t_s >= d->t_s + d->detour.depart_s &&
                                            d->t_s + d->detour.depart_s > since)
    soc = 1.0;  // recharged: the UAV leaves the rendezvous with a full battery
  return soc;
}

json MissionView::scene() const {
  const auto& sc = world_->scenario;
  const auto& g = world_->graph;
  json nodes = json::array();
  for (int i = 0; i < g.node_count(); ++i) nodes.push_back({{"id", g.id(i)}, {"x", g.xy(i).x}, {"y", g.xy(i).y}});
  json edges = json::array();
  for (const auto& e : sc.road_edges) edges.push_back({g.id(e.a), g.id(e.b)});
  json tour = json::array();
  for (int k = 0; k <= sc.legs(); ++k) tour.push_back({sc.tour_point(k).x, sc.tour_point(k).y});
  json tasks = json::array();
  for (int n : sc.ugv.task_nodes) tasks.push_back(g.id(n));
  return {{"scenario", sc.name},
          {"scenario_hash", sc.hash},
          {"legs", sc.legs()},
          {"road_nodes", nodes},
          {"road_edges", edges},
          {"tour", tour},
          {"ugv_task_nodes", tasks},
          {"ugv_start", g.id(sc.ugv.start_node)},
          {"battery_j", sc.uav.battery_j},
          {"speeds_mps", {{"uav_be", sc.uav.speed_be_mps}, {"uav_br", sc.uav.speed_br_mps}, {"ugv", sc.ugv.speed_mps}}},
          {"recharge_s", sc.recharge_s}};
}

json MissionView::state(double t_s) const {
  const auto& g = world_->graph;
  const Pose uav = uav_at(t_s);
  std::string ugv_phase;
  const auto ugv_state = ugv_road_state_at(end_time() ? std::min(t_s, *end_time()) : t_s, &ugv_phase);
  const auto ugv_xy = g.position_xy(ugv_state.position);
  json s = {{"sim_time_s", t_s},
            {"latest_sim_time_s", latest_t_},
            {"time_scale", time_scale_},
            {"records", records_.size()},
            {"announced", announcement_.has_value()},
            {"pending", pending_at(t_s)},
            {"uav", {{"x", uav.xy.x}, {"y", uav.xy.y}, {"phase", uav.phase}, {"soc", soc_at(t_s)}}},
            {"ugv",
             {{"x", ugv_xy.x},
              {"y", ugv_xy.y},
              {"phase", ugv_phase},
              {"edge", {g.id(ugv_state.position.from), g.id(ugv_state.position.to)}},
              {"offset_m", ugv_state.position.offset_m},
              {"heading_task", ugv_state.heading_task}}},
            {"decision", nullptr},
            {"plan", nullptr},
            {"outcome", nullptr}};
  if (announcement_) {
    s["risk"] = {{"delta", (*announcement_)["delta"]}, {"policy_risk", announcement_->value("policy_risk", json())},
                 {"policy_expected_time_s", announcement_->value("policy_expected_time_s", json())}};
    s["mission"] = {{"team_id", announcement_->value("team_id", "")}, {"seed", announcement_->value("seed", json())},
                    {"scenario", announcement_->value("scenario", "")}};
  }
  const Decision* d = decision_at(t_s);
  int decided = 0, rendezvous = 0;
  for (const auto& x : decisions_)
    if (x.t_s <= t_s) {
      ++decided;
      rendezvous += x.rendezvous ? 1 : 0;
    }
  s["decisions"] = decided;
  s["rendezvous_count"] = rendezvous;
  if (d) {
    const json& r = d->record;
    s["decision"] = {{"k", d->k},           {"t_s", d->t_s},
                     {"action", r["action"]}, {"probabilities", r["probabilities"]},
                     {"soc", r.value("soc", json())}, {"off_model", r.value("off_model", false)}};
    if (d->rendezvous && t_s <= d->t_s + d->detour.depart_s) {
      json path = json::array();
      for (const auto& p : common::detour_polyline(*world_, d->detour)) path.push_back({p.x, p.y});
      const json& rp = r["rendezvous"];
      s["plan"] = {{"plan_id", rp.value("plan_id", json())},
                   {"node", rp["node"]},
                   {"x", d->rp.xy.x},
                   {"y", d->rp.xy.y},
                   {"decided_at_s", d->t_s},
                   {"meet_time_s", d->t_s + d->rp.meet_after_s},
                   {"depart_time_s", d->t_s + d->detour.depart_s},
                   {"ugv_path", rp["ugv_path"]},
                   {"detour_xy", path}};
    }
  }
  if (outcome_ && t_s >= end_time().value_or(0.0)) {
    const json& o = *outcome_;
    s["outcome"] = {{"outcome", o["outcome"]},
                    {"reason", o.value("reason", "")},
                    {"total_time_s", o.value("total_time_s", json())},
                    {"rendezvous_count", o.value("rendezvous_count", json())},
                    {"distance_m", o.value("distance_m", json())}};
  }
  if (outcome_) s["end_time_s"] = end_time().value_or(latest_t_);
  if (last_uav_report_) s["uav_report"] = *last_uav_report_;
  if (last_ugv_report_) s["ugv_report"] = *last_ugv_report_;
  return s;
}

json MissionView::records(std::size_t from) const {
  json out = json::array();
  for (std::size_t i = from; i < records_.size(); ++i) {
    json r = records_[i];
    r["i"] = i;
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace rdv::view
