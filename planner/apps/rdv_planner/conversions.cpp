#include "conversions.hpp"

#include <cmath>

#include "rdv/common/error.hpp"
#include "rdv/dds/topics.hpp"
#include "rdv/mission/mission_log.hpp"

namespace rdv::planner_node {

using nlohmann::json;

namespace {

void finite(double v, const char* field) {
  if (!std::isfinite(v)) throw InputError(std::string(field) + " is not finite");
}

}  // namespace

DecisionPoint to_decision_point(const msg::UavState& m) {
  finite(m.sim_time_s(), "sim_time_s");
  finite(m.energy_j(), "energy_j");
  finite(m.x(), "x");
  finite(m.y(), "y");
  DecisionPoint p;
  p.request_id = m.request_id();
  p.k = static_cast<int>(m.k());
  if (m.k() > 1000000u) throw InputError("k = " + std::to_string(m.k()) + " is out of range");
  p.t_s = m.sim_time_s();
  p.energy_j = m.energy_j();
  p.xy = {m.x(), m.y()};
  return p;
}

UgvReport to_ugv_report(const msg::UgvState& m, const common::World& w) {
  finite(m.sim_time_s(), "sim_time_s");
  finite(m.offset_m(), "offset_m");
  const int from = w.scenario.node_index(m.edge_from());
  const int to = w.scenario.node_index(m.edge_to());
  if (from < 0) throw InputError("edge_from: unknown road node \"" + m.edge_from() + "\"");
  if (to < 0) throw InputError("edge_to: unknown road node \"" + m.edge_to() + "\"");
  if (from != to && !w.graph.has_edge(from, to))
    throw InputError("no road edge " + m.edge_from() + "-" + m.edge_to());
  if (m.heading_task() >= w.scenario.ugv.task_nodes.size())
    throw InputError("heading_task = " + std::to_string(m.heading_task()) + " is out of range");
  UgvReport r;
  r.t_s = m.sim_time_s();
  r.state.heading_task = static_cast<int>(m.heading_task());
  r.state.position = w.graph.normalize({from, to, m.offset_m()});  // throws on a bad offset
  return r;
}

UavOutcome to_uav_outcome(const msg::MissionEvent& m) {
  json j;
  try {
    j = json::parse(m.json_payload());
  } catch (const json::exception& e) {
    throw InputError(std::string("outcome payload is not JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError("outcome payload must be a JSON object");
  UavOutcome o;
  try {
    o.outcome = j.at("outcome").get<std::string>();
    o.total_time_s = j.at("total_time_s").get<double>();
    o.distance_m = j.at("distance_m").get<double>();
    o.final_energy_j = j.at("final_energy_j").get<double>();
    o.rendezvous_count = j.at("rendezvous_count").get<int>();
    o.reason = j.value("reason", std::string{});
  } catch (const json::exception& e) {
    throw InputError(std::string("outcome payload: ") + e.what());
  }
  finite(o.total_time_s, "total_time_s");
  finite(o.distance_m, "distance_m");
  finite(o.final_energy_j, "final_energy_j");
  o.extra = j;
  return o;
}

msg::UavCommand to_msg(const CommandOut& c, const MissionConfig& cfg, const common::World& w, std::uint64_t seq) {
  msg::UavCommand m;
  m.team_id(cfg.team_id);
  m.vehicle_id(cfg.uav_id);
  m.sim_time_s(c.t_s);
  m.seq(seq);
  m.request_id(c.request_id);
  m.k(static_cast<std::uint32_t>(c.k));
  m.action(static_cast<std::int32_t>(c.action));
  m.rendezvous_node(c.rendezvous_node >= 0 ? w.graph.id(c.rendezvous_node) : std::string());
  m.x(c.xy.x);
  m.y(c.xy.y);
  m.meet_time_s(c.meet_time_s);
  m.off_model(c.off_model);
  m.plan_id(c.plan_id);
  return m;
}

msg::RendezvousPlan to_msg(const PlanOut& p, const MissionConfig& cfg, const common::World& w, std::uint64_t seq) {
  msg::RendezvousPlan m;
  m.team_id(cfg.team_id);
  m.ugv_id(cfg.ugv_id);
  m.sim_time_s(p.t_s);
  m.seq(seq);
  m.plan_id(p.plan_id);
  m.uav_id(cfg.uav_id);
  m.k(static_cast<std::uint32_t>(p.k));
  m.node_id(w.graph.id(p.node));
  m.x(p.xy.x);
  m.y(p.xy.y);
  m.meet_time_s(p.meet_time_s);
  m.recharge_s(p.recharge_s);
  std::vector<std::string> path;
  for (int n : p.path) path.push_back(w.graph.id(n));
  m.detour_path(path);
  m.ugv_start_edge_from(w.graph.id(p.ugv_start.position.from));
  m.ugv_start_edge_to(w.graph.id(p.ugv_start.position.to));
  m.ugv_start_offset_m(p.ugv_start.position.offset_m);
  const auto xy = w.graph.position_xy(p.ugv_start.position);
  m.ugv_start_x(xy.x);
  m.ugv_start_y(xy.y);
  return m;
}

msg::MissionAnnouncement announcement(const MissionConfig& cfg, const common::Scenario& sc, double delta,
                                      msg::MissionState state, double sim_time_s, std::uint64_t seq,
                                      std::uint32_t incarnation, std::uint64_t mission_id) {
  msg::MissionAnnouncement m;
  m.team_id(cfg.team_id);
  m.sim_time_s(sim_time_s);
  m.seq(seq);
  m.scenario_name(sc.name);
  m.scenario_hash(sc.hash);
  m.delta(delta);
  m.seed(cfg.seed);
  m.time_scale(cfg.time_scale);
  m.tour_length_k(static_cast<std::uint32_t>(sc.legs()));
  m.uav_id(cfg.uav_id);
  m.ugv_id(cfg.ugv_id);
  m.planner_id(cfg.planner_id);
  m.state(state);
  m.incarnation(incarnation);
  m.mission_id(mission_id);
  return m;
}

json to_json(const msg::RendezvousStatus& m) {
  return mission::mission_log::rendezvous_status(m.vehicle_id(), m.sim_time_s(), m.plan_id(), dds::to_string(m.status()));
}

json to_json(const msg::UavState& m) {
  return mission::mission_log::uav_state(m.sim_time_s(), m.k(), m.energy_j(), m.x(), m.y(), dds::to_string(m.phase()));
}

json to_json(const msg::UgvState& m) {
  return mission::mission_log::ugv_state(m.sim_time_s(), m.edge_from(), m.edge_to(), m.offset_m(), m.heading_task(),
                                         dds::to_string(m.phase()));
}

msg::CheckpointRestore restore_msg(const MissionConfig& cfg, const std::string& vehicle_id, std::uint64_t seq,
                                   std::uint64_t request_id, const std::optional<std::string>& copy) {
  msg::CheckpointRestore m;
  m.team_id(cfg.team_id);
  m.vehicle_id(vehicle_id);
  m.seq(seq);
  m.request_id(request_id);
  m.found(copy.has_value());
  m.record_json(copy.value_or(std::string()));
  return m;
}

msg::MissionEvent log_event(const std::string& line, const MissionConfig& cfg, std::uint64_t line_no) {
  const json record = json::parse(line);
  msg::MissionEvent m;
  m.team_id(cfg.team_id);
  m.source_id(cfg.planner_id);
  const auto t = record.find("t_s");
  m.sim_time_s(t != record.end() && t->is_number() ? t->get<double>() : 0.0);
  m.seq(line_no);
  m.kind(mission::mission_log::kMissionEventKind);
  m.text(record.value("kind", ""));
  const auto k = record.find("k");
  m.k(k != record.end() && k->is_number_unsigned() ? k->get<std::uint32_t>() : 0u);
  m.json_payload(line);
  return m;
}

}  // namespace rdv::planner_node
