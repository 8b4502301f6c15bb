#include "conversions.hpp"

#include <cmath>

#include "rdv/common/error.hpp"

namespace rdv::ugv_node {

namespace {

msg::UgvPhase to_msg(ugv::Phase p) {
  switch (p) {
    case ugv::Phase::kPatrolling: return msg::UGV_PATROLLING;
    case ugv::Phase::kDetouring: return msg::UGV_DETOURING;
    case ugv::Phase::kWaiting: return msg::UGV_WAITING;
    case ugv::Phase::kCharging: return msg::UGV_CHARGING;
    case ugv::Phase::kReturning: return msg::UGV_RETURNING;
  }
  return msg::UGV_PATROLLING;
}

msg::RendezvousStatusKind to_msg(ugv::RendezvousStatus s) {
  switch (s) {
    case ugv::RendezvousStatus::kArrived: return msg::RDV_ARRIVED;
    case ugv::RendezvousStatus::kCharging: return msg::RDV_CHARGING;
    case ugv::RendezvousStatus::kDone: return msg::RDV_DONE;
    case ugv::RendezvousStatus::kAborted: return msg::RDV_ABORTED;
  }
  return msg::RDV_ABORTED;
}

}  // namespace

msg::UgvState to_msg(const ugv::StateAnswer& a, const common::World& w, const Ids& ids, std::uint64_t seq) {
  msg::UgvState m;
  m.team_id(ids.team_id);
  m.vehicle_id(ids.ugv_id);
  m.sim_time_s(a.t_s);
  m.seq(seq);
  m.edge_from(w.graph.id(a.state.position.from));
  m.edge_to(w.graph.id(a.state.position.to));
  m.offset_m(a.state.position.offset_m);
  m.heading_task(static_cast<std::uint32_t>(a.state.heading_task));
  const auto xy = w.graph.position_xy(a.state.position);
  m.x(xy.x);
  m.y(xy.y);
  m.phase(to_msg(a.phase));
  m.uav_id(ids.uav_id);
  m.request_id(a.request_id);
  return m;
}

msg::RendezvousStatus to_msg(const ugv::StatusReport& s, const Ids& ids, std::uint64_t seq) {
  msg::RendezvousStatus m;
  m.team_id(ids.team_id);
  m.vehicle_id(ids.ugv_id);
  m.sim_time_s(s.t_s);
  m.seq(seq);
  m.plan_id(s.plan_id);
  m.status(to_msg(s.status));
  return m;
}

ugv::Plan to_plan(const msg::RendezvousPlan& m, const common::World& w) {
  if (!std::isfinite(m.sim_time_s()) || !std::isfinite(m.meet_time_s()) || !std::isfinite(m.recharge_s()))
    throw InputError("plan times must be finite");
  if (m.k() > 1000000u) throw InputError("plan k is out of range");
  ugv::Plan p;
  p.plan_id = m.plan_id();
  p.k = static_cast<int>(m.k());
  p.t0_s = m.sim_time_s();
  p.node = w.scenario.node_index(m.node_id());
  if (p.node < 0) throw InputError("node_id: unknown road node \"" + m.node_id() + "\"");
  p.meet_time_s = m.meet_time_s();
  p.recharge_s = m.recharge_s();
  for (std::size_t i = 0; i < m.detour_path().size(); ++i) {
    const int n = w.scenario.node_index(m.detour_path()[i]);
    if (n < 0) throw InputError("detour_path[" + std::to_string(i) + "]: unknown road node \"" + m.detour_path()[i] + "\"");
    if (!p.path.empty() && !w.graph.has_edge(p.path.back(), n))
      throw InputError("detour_path[" + std::to_string(i) + "]: no road edge from " + m.detour_path()[i - 1]);
    p.path.push_back(n);
  }
  if (p.path.empty() || p.path.back() != p.node) throw InputError("detour_path must end at the rendezvous node");
  return p;
}

nlohmann::json checkpoint_json(const ugv::Plan& p) {
  return {{"plan_id", p.plan_id}, {"k", p.k},       {"t0_s", p.t0_s},           {"node", p.node},
          {"path", p.path},       {"meet_time_s", p.meet_time_s}, {"recharge_s", p.recharge_s}};
}

ugv::Plan plan_from_checkpoint(const nlohmann::json& j, const common::World& w) {
  ugv::Plan p;
  p.plan_id = j.at("plan_id").get<std::uint64_t>();
  p.k = j.at("k").get<int>();
  p.t0_s = j.at("t0_s").get<double>();
  p.node = j.at("node").get<int>();
  p.path = j.at("path").get<std::vector<int>>();
  p.meet_time_s = j.at("meet_time_s").get<double>();
  p.recharge_s = j.at("recharge_s").get<double>();
  if (p.node < 0 || p.node >= w.graph.node_count()) throw InputError("checkpoint: plan node out of range");
  for (int n : p.path)
    if (n < 0 || n >= w.graph.node_count()) throw InputError("checkpoint: plan path node out of range");
  return p;
}

bool is_rendezvous_command(const msg::UavCommand& m) {
  if (m.action() < 0 || m.action() > 3) throw InputError("action = " + std::to_string(m.action()) + " is not an action");
  return m.action() >= 2;
}

}  // namespace rdv::ugv_node
