#include "ugv_node.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <cmath>
#include <cstdio>
#include <utility>

#include "rdv/common/error.hpp"

namespace rdv::ugv_node {

namespace asio = boost::asio;
using namespace std::chrono_literals;

UgvNode::UgvNode(asio::io_context& io, common::Scenario scenario, UgvOptions opt)
    : io_(io),
      world_(std::make_unique<common::World>(std::move(scenario))),
      opt_(std::move(opt)),
      loop_(io, "ugv", opt_.quiet),
      outbox_timer_(io) {
  participant_ = std::make_unique<dds::Participant>(opt_.dds);
  state_writer_ = std::make_unique<dds::Writer<msg::UgvState>>(
      *participant_,
      dds::WriterOptions{.topic_name = {}, .qos = dds::with_manual_liveliness(dds::qos_state(opt_.dds))});
  status_writer_ = std::make_unique<dds::Writer<msg::RendezvousStatus>>(*participant_);
  event_writer_ = std::make_unique<dds::Writer<msg::MissionEvent>>(*participant_);
  dds::ReaderOptions ann_opts;
  ann_opts.qos = dds::with_manual_liveliness(dds::qos_latched(opt_.dds));
  ann_opts.on_liveliness = loop_.planner_watch([this] { return mission_.has_value(); });
  announce_reader_ = std::make_unique<dds::Reader<msg::MissionAnnouncement>>(
      *participant_, [this](const msg::MissionAnnouncement& m) { asio::post(io_, [this, m] { handle(m); }); },
      std::move(ann_opts));
  uav_reader_ = std::make_unique<dds::Reader<msg::UavState>>(*participant_, [this](const msg::UavState& m) {
    if (m.request_id() == 0) return;  // phase changes are not questions for the UGV
    asio::post(io_, [this, m] { handle(Input(m)); });
  });
  command_reader_ = std::make_unique<dds::Reader<msg::UavCommand>>(
      *participant_, [this](const msg::UavCommand& m) { asio::post(io_, [this, m] { handle(Input(m)); }); });
  plan_reader_ = std::make_unique<dds::Reader<msg::RendezvousPlan>>(
      *participant_, [this](const msg::RendezvousPlan& m) { asio::post(io_, [this, m] { handle(Input(m)); }); });
  loop_.keep_alive(state_writer_->native(), opt_.dds.liveliness_lease_s);
  loop_.on_quit([this] {
    outbox_timer_.cancel();
    state_writer_->wait_for_acknowledgments(1000ms);
  });
}

UgvNode::~UgvNode() = default;

int UgvNode::run() {
  progress("[ugv] " + opt_.ids.ugv_id + " of team " + opt_.ids.team_id + " waiting for a mission announcement on domain " +
           std::to_string(opt_.dds.domain_id));
  return loop_.run(opt_.planner_wait_s, [this] { return mission_.has_value(); });
}

void UgvNode::reject(const std::string& what, const std::string& why, int k) {
  spdlog::warn("ugv: rejected {}: {}", what, why);
  msg::MissionEvent e;
  e.team_id(opt_.ids.team_id);
  e.source_id(opt_.ids.ugv_id);
  e.seq(++seq_);
  e.kind("rejected");
  e.text(what + ": " + why);
  e.k(static_cast<std::uint32_t>(k < 0 ? 0 : k));
  event_writer_->write(e);
}

void UgvNode::handle(const msg::MissionAnnouncement& m) {
  if (m.team_id() != opt_.ids.team_id) {
    spdlog::info("ugv: ignoring the announcement of team \"{}\"", m.team_id());
    return;
  }
  if (m.ugv_id() != opt_.ids.ugv_id || m.uav_id() != opt_.ids.uav_id) {
    spdlog::warn("ugv: rejected announcement naming UGV \"{}\" / UAV \"{}\"", m.ugv_id(), m.uav_id());
    return;
  }
  const auto& sc = world_->scenario;
  if (m.scenario_hash() != sc.hash) {
    spdlog::error("ugv: the mission is for scenario \"{}\" (hash {}), this agent loaded \"{}\" (hash {})", m.scenario_name(),
                  m.scenario_hash(), sc.name, sc.hash);
    quit(dds::kExitError);
    return;
  }
  if (!std::isfinite(m.time_scale()) || m.time_scale() < 0.0) {
    spdlog::warn("ugv: rejected announcement with time scale {}", m.time_scale());
    return;
  }
  if (mission_ && mission_->seq() >= m.seq()) return;
  mission_ = m;
  if (m.state() == msg::MISSION_FINISHED || m.state() == msg::MISSION_ABORTED) {
    progress(std::string("[ugv] mission ") + (m.state() == msg::MISSION_FINISHED ? "finished" : "aborted") +
             " by the planner: exiting");
    quit(dds::kExitOk);
    return;
  }
  if (!executor_) {
    scheduler_ = std::make_unique<AsioScheduler>(io_, m.time_scale());
    vehicle_ = std::make_unique<ugv::SimulatedUgv>(*world_);
    ugv::UgvExecutor::Callbacks cb;
    cb.on_state = [this](const ugv::StateAnswer& a) {
      outbox_.push_back(to_msg(a, *world_, opt_.ids, ++seq_));
      flush_outbox();
      const auto xy = world_->graph.position_xy(a.state.position);
      char buf[200];
      std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  (%.0f, %.0f) heading to task %d, %s", a.t_s, xy.x, xy.y,
                    a.state.heading_task, ugv::to_string(a.phase));
      progress(buf);
    };
    cb.on_rendezvous_status = [this](const ugv::StatusReport& s) {
      if (loop_.over()) return;
      if (!status_writer_->write(to_msg(s, opt_.ids, ++seq_))) spdlog::error("ugv: RendezvousStatus not written");
      char buf[160];
      std::snprintf(buf, sizeof buf, "[ugv] t = %10.2f s  rendezvous %llu: %s", s.t_s,
                    static_cast<unsigned long long>(s.plan_id), ugv::to_string(s.status));
      progress(buf);
    };
    executor_ = std::make_unique<ugv::UgvExecutor>(*world_, *vehicle_, *scheduler_, cb);
    progress("[ugv] mission announced: seed " + std::to_string(m.seed()) + ", time scale " + std::to_string(m.time_scale()));
    while (!before_mission_.empty()) {
      const Input in = before_mission_.front();
      before_mission_.pop_front();
      dispatch(in);
    }
  }
}

void UgvNode::handle(const Input& in) {
  if (loop_.over()) return;
  if (!executor_) {
    if (before_mission_.size() < 10000) before_mission_.push_back(in);
    return;
  }
  dispatch(in);
}

void UgvNode::dispatch(const Input& in) {
  try {
    if (const auto* s = std::get_if<msg::UavState>(&in)) {
      if (s->team_id() != opt_.ids.team_id || s->vehicle_id() != opt_.ids.uav_id)
        return reject("UavState", "unknown team \"" + s->team_id() + "\" or vehicle \"" + s->vehicle_id() + "\"", -1);
      if (s->k() > 1000000u) return reject("UavState", "k out of range", -1);
      if (!std::isfinite(s->energy_j()) || !std::isfinite(s->x()) || !std::isfinite(s->y()))
        return reject("UavState", "energy or position not finite", static_cast<int>(s->k()));
      if (!origin_set_) {
        const double scale = mission_->time_scale();
        const double behind_s = scale > 0.0 && std::isfinite(s->sim_time_s()) ? s->sim_time_s() / scale : 0.0;
        scheduler_->set_origin(std::chrono::steady_clock::now() - dds::steady_duration(behind_s));
        origin_set_ = true;
      }
      const std::string why = executor_->on_decision_point(static_cast<int>(s->k()), s->sim_time_s(), s->request_id());
      if (!why.empty()) reject("UavState", why, static_cast<int>(s->k()));
    } else if (const auto* c = std::get_if<msg::UavCommand>(&in)) {
      if (c->team_id() != opt_.ids.team_id || c->vehicle_id() != opt_.ids.uav_id)
        return reject("UavCommand", "unknown team \"" + c->team_id() + "\" or vehicle \"" + c->vehicle_id() + "\"", -1);
      if (c->k() > 1000000u) return reject("UavCommand", "k out of range", -1);
      const std::string why = executor_->on_command(static_cast<int>(c->k()), c->request_id(), is_rendezvous_command(*c));
      if (!why.empty()) reject("UavCommand", why, static_cast<int>(c->k()));
    } else if (const auto* p = std::get_if<msg::RendezvousPlan>(&in)) {
      if (p->team_id() != opt_.ids.team_id || p->ugv_id() != opt_.ids.ugv_id)
        return reject("RendezvousPlan", "unknown team \"" + p->team_id() + "\" or UGV \"" + p->ugv_id() + "\"", -1);
      const ugv::Plan plan = to_plan(*p, *world_);
      const std::string why = executor_->on_plan(plan);
      if (!why.empty()) return reject("RendezvousPlan", why, plan.k);
      char buf[200];
      std::snprintf(buf, sizeof buf, "[ugv] rendezvous plan %llu for tour node %d: meet at %s at t = %.2f s",
                    static_cast<unsigned long long>(plan.plan_id), plan.k, p->node_id().c_str(), plan.meet_time_s);
      progress(buf);
    }
  } catch (const Error& e) {
    reject(std::holds_alternative<msg::UavState>(in) ? "UavState"
           : std::holds_alternative<msg::UavCommand>(in) ? "UavCommand"
                                                         : "RendezvousPlan",
           e.what(), -1);
  }
}

void UgvNode::flush_outbox() {
  if (outbox_.empty() || loop_.over()) return;
  if (state_writer_->matched_count() >= 1) {
    while (!outbox_.empty()) {
      if (!state_writer_->write(outbox_.front())) spdlog::error("ugv: UgvState not written");
      outbox_.pop_front();
    }
    return;
  }
  dds::run_after(outbox_timer_, 10ms, [this] { flush_outbox(); });
}

}  // namespace rdv::ugv_node
