#include "planner_node.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "conversions.hpp"
#include "map_writer.hpp"
#include "rdv/common/error.hpp"

namespace rdv::planner_node {

using nlohmann::json;
namespace asio = boost::asio;
using namespace std::chrono_literals;

namespace {

void write_json_atomically(const std::filesystem::path& path, const json& j) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw InputError("cannot write " + tmp);
    f << j.dump(2) << '\n';
    if (!f) throw InputError("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}


}  // namespace

PlannerNode::PlannerNode(asio::io_context& io, PlannerOptions opt, std::shared_ptr<const planner::Policy> policy)
    : io_(io),
      opt_(std::move(opt)),
      policy_(std::move(policy)),
      planner_(policy_, opt_.mission,
               {
                   .send_command = [this](const CommandOut& c) {
                     if (!command_writer_->write(to_msg(c, opt_.mission, planner_.world(), ++seq_)))
                       spdlog::error("planner: UavCommand for k = {} not written", c.k);
                     char buf[200];
                     if (c.rendezvous_node >= 0)
                       std::snprintf(buf, sizeof buf, "[planner]                 -> %s at road node %s, meet at t = %.2f s%s",
                                     planner::to_string(c.action), planner_.world().graph.id(c.rendezvous_node).c_str(),
                                     c.meet_time_s, c.off_model ? " (off model)" : "");
                     else
                       std::snprintf(buf, sizeof buf, "[planner]                 -> %s%s", planner::to_string(c.action),
                                     c.off_model ? " (off model)" : "");
                     progress(buf);
                   },
                   .send_plan = [this](const PlanOut& p) {
                     if (!plan_writer_->write(to_msg(p, opt_.mission, planner_.world(), ++seq_)))
                       spdlog::error("planner: RendezvousPlan {} not written", p.plan_id);
                   },
                   .log = [this](const json& r) { log(r); },
                   .finished = [this](const json& s) { on_finished(s); },
               }),
      ready_timer_(io),
      timeout_timer_(io) {
  std::filesystem::create_directories(opt_.out_dir);
  const auto log_path = std::filesystem::path(opt_.out_dir) / "mission_log.jsonl";
  log_file_.open(log_path, std::ios::out | std::ios::trunc);
  if (!log_file_) throw InputError("cannot open the mission log " + log_path.string());

  participant_ = std::make_unique<dds::Participant>(opt_.dds);
  announce_writer_ = std::make_unique<dds::Writer<msg::MissionAnnouncement>>(
      *participant_, dds::WriterOptions{.topic_name = {}, .qos = dds::with_manual_liveliness(dds::qos_latched(opt_.dds))});
  heartbeat_ = std::make_unique<dds::LivelinessHeartbeat>(io_, announce_writer_->native(), opt_.dds.liveliness_lease_s);
  command_writer_ = std::make_unique<dds::Writer<msg::UavCommand>>(*participant_);
  plan_writer_ = std::make_unique<dds::Writer<msg::RendezvousPlan>>(*participant_);
  event_writer_ = std::make_unique<dds::Writer<msg::MissionEvent>>(*participant_);

  // Listener callbacks: copy the sample onto the io_context and return (never block).
  auto post = [this](auto m) { asio::post(io_, [this, m = std::move(m)] { handle(m); }); };
  dds::ReaderOptions uav_opts;
  uav_opts.on_liveliness = [this](const dds::LivelinessChange& c) {
    if (c.writer_lost() && c.alive_count == 0)  // no writer of this topic left alive
      asio::post(io_, [this] {
        if (running_ && !planner_.finished()) {
          log({{"kind", "liveliness"}, {"vehicle", opt_.mission.uav_id}, {"alive", false}});
          planner_.abort("aborted", "uav_lost: the UAV agent's liveliness lease expired");
        }
      });
  };
  dds::ReaderOptions ugv_opts;
  ugv_opts.on_liveliness = [this](const dds::LivelinessChange& c) {
    if (c.writer_lost() && c.alive_count == 0)  // no writer of this topic left alive
      asio::post(io_, [this] {
        if (running_ && !planner_.finished()) {
          log({{"kind", "liveliness"}, {"vehicle", opt_.mission.ugv_id}, {"alive", false}});
          planner_.abort("ugv_lost", "the UGV agent's liveliness lease expired");
        }
      });
  };
  uav_opts.qos = dds::with_manual_liveliness(dds::qos_state(opt_.dds));
  ugv_opts.qos = dds::with_manual_liveliness(dds::qos_state(opt_.dds));
  uav_reader_ = std::make_unique<dds::Reader<msg::UavState>>(*participant_, [post](const msg::UavState& m) { post(m); },
                                                             std::move(uav_opts));
  ugv_reader_ = std::make_unique<dds::Reader<msg::UgvState>>(*participant_, [post](const msg::UgvState& m) { post(m); },
                                                             std::move(ugv_opts));
  status_reader_ = std::make_unique<dds::Reader<msg::RendezvousStatus>>(
      *participant_, [post](const msg::RendezvousStatus& m) { post(m); });
  request_reader_ = std::make_unique<dds::Reader<msg::RendezvousRequest>>(
      *participant_, [post](const msg::RendezvousRequest& m) { post(m); });
  mission_event_reader_ =
      std::make_unique<dds::Reader<msg::MissionEvent>>(*participant_, [post](const msg::MissionEvent& m) { post(m); });
}

PlannerNode::~PlannerNode() = default;

void PlannerNode::log(json record) {
  record["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  log_file_ << record.dump() << '\n';
  log_file_.flush();
}

void PlannerNode::progress(const std::string& line) {
  if (opt_.quiet) return;
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

bool PlannerNode::our_team(const std::string& team, const char* topic) {
  if (team == opt_.mission.team_id) return true;
  log({{"kind", "rejected"}, {"message", topic}, {"reason", "unknown team id \"" + team + "\""}});
  spdlog::warn("planner: rejected {} from unknown team \"{}\"", topic, team);
  return false;
}

void PlannerNode::announce(msg::MissionState state) {
  last_state_ = state;
  if (!announce_writer_->write(announcement(opt_.mission, planner_.world().scenario, policy_->info.delta, state, 0.0, ++seq_)))
    spdlog::error("planner: mission announcement not written");
}

void PlannerNode::check_ready() {
  if (done_) return;
  // Every peer endpoint this mission needs is matched: the UAV (state, status, events,
  // commands) and the UGV (state, commands, plans).
  const bool ready = uav_reader_->matched_count() >= 1 && ugv_reader_->matched_count() >= 1 &&
                     command_writer_->matched_count() >= 2 && plan_writer_->matched_count() >= 1 &&
                     mission_event_reader_->matched_count() >= 1 && announce_writer_->matched_count() >= 2;
  if (ready) {
    running_ = true;
    running_since_ = std::chrono::steady_clock::now();
    announce(msg::MISSION_RUNNING);
    log({{"kind", "mission_running"}});
    progress("[planner] UAV and UGV agents matched: mission running");
    return;
  }
  ready_timer_.expires_after(20ms);
  ready_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) check_ready();
  });
}

int PlannerNode::run() {
  const auto& sc = planner_.world().scenario;
  const auto& info = policy_->info;
  log({{"kind", "mission_announced"}, {"team_id", opt_.mission.team_id}, {"scenario", sc.name}, {"scenario_hash", sc.hash},
       {"seed", opt_.mission.seed}, {"delta", info.delta}, {"time_scale", opt_.mission.time_scale}, {"legs", sc.legs()},
       {"policy_expected_time_s", info.expected_time_s}, {"policy_risk", info.risk}, {"domain", opt_.dds.domain_id}});
  announce(msg::MISSION_ANNOUNCED);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "[planner] mission %s: scenario %s, %d legs, delta %.4g (policy: %.1f s expected, risk %.4f), seed %llu, "
                "domain %u; waiting for the UAV and UGV agents",
                opt_.mission.team_id.c_str(), sc.name.c_str(), sc.legs(), info.delta, info.expected_time_s, info.risk,
                static_cast<unsigned long long>(opt_.mission.seed), opt_.dds.domain_id);
  progress(buf);
  check_ready();
  heartbeat_->start();
  if (opt_.timeout_s > 0.0) {
    timeout_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(opt_.timeout_s)));
    timeout_timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec || planner_.finished()) return;
      if (!running_) {
        log({{"kind", "timeout"}, {"reason", "the agents never matched"}});
        planner_.abort("aborted", "timeout: the UAV and UGV agents did not join within the time limit");
      } else {
        planner_.abort("aborted", "timeout: the mission did not end within the time limit");
      }
    });
  }
  io_.run();
  return exit_code_;
}

void PlannerNode::on_finished(const json& summary) {
  done_ = true;
  const std::string outcome = summary.at("outcome").get<std::string>();
  exit_code_ = (outcome == "completed" || outcome == "uav_depleted") ? kExitMissionRan : kExitMissionAborted;
  const auto out = std::filesystem::path(opt_.out_dir);
  json s = summary;
  if (running_)
    s["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - running_since_).count();
  const auto& d = planner_.decide_wall_s();
  if (!d.empty()) {
    double sum = 0.0;
    for (double x : d) sum += x;
    s["planner_decide_mean_s"] = sum / static_cast<double>(d.size());
  }
  try {
    write_json_atomically(out / "summary.json", s);
    write_route_map(out / "map", planner_.world(), s);
  } catch (const std::exception& e) {
    spdlog::error("planner: {}", e.what());
    exit_code_ = kExitError;
  }
  announce(exit_code_ == kExitMissionRan ? msg::MISSION_FINISHED : msg::MISSION_ABORTED);
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "[planner] outcome %s%s%s: total time %.3f s, %d rendezvous, %d decisions; summary in %s",
                outcome.c_str(), s.contains("reason") ? " (" : "",
                s.contains("reason") ? (s["reason"].get<std::string>() + ")").c_str() : "",
                s["total_time_s"].is_number() ? s["total_time_s"].get<double>() : 0.0, s["rendezvous_count"].get<int>(),
                s["decisions"].get<int>(), (out / "summary.json").c_str());
  progress(buf);
  // Let the agents see the final announcement (reliable) before the participant goes. A dead
  // peer stays matched (and never acknowledges) until its participant lease ends: bounded wait.
  announce_writer_->wait_for_acknowledgments(1000ms);
  ready_timer_.cancel();
  timeout_timer_.cancel();
  heartbeat_->stop();
  io_.stop();
}

void PlannerNode::handle(const msg::UavState& m) {
  if (!our_team(m.team_id(), "uav_state")) return;
  if (m.vehicle_id() != opt_.mission.uav_id) {
    planner_.note({{"kind", "rejected"}, {"message", "uav_state"}, {"reason", "unknown vehicle id \"" + m.vehicle_id() + "\""}});
    spdlog::warn("planner: rejected UavState from unknown vehicle \"{}\"", m.vehicle_id());
    return;
  }
  if (m.request_id() == 0) {  // a phase change: log only
    planner_.note(to_json(m));
    return;
  }
  const auto& sc = planner_.world().scenario;
  const bool plausible = std::isfinite(m.sim_time_s()) && std::isfinite(m.energy_j()) &&
                         m.k() < static_cast<std::uint32_t>(sc.legs());
  if (plausible) {  // printed first: the decision (and its progress line) may follow at once
    char buf[200];
    std::snprintf(buf, sizeof buf, "[planner] t = %10.2f s  tour node %2u/%d  state of charge %5.1f %%", m.sim_time_s(),
                  m.k(), sc.legs(), 100.0 * m.energy_j() / sc.uav.battery_j);
    progress(buf);
  }
  std::string why;
  try {
    why = planner_.on_decision_point(to_decision_point(m));
  } catch (const Error& e) {
    why = e.what();
    planner_.note({{"kind", "rejected"}, {"message", "uav_state"}, {"reason", why}});
  }
  if (!why.empty()) spdlog::warn("planner: rejected UavState (request {}, k {}): {}", m.request_id(), m.k(), why);
}

void PlannerNode::handle(const msg::UgvState& m) {
  if (!our_team(m.team_id(), "ugv_state")) return;
  if (m.vehicle_id() != opt_.mission.ugv_id) {
    planner_.note({{"kind", "rejected"}, {"message", "ugv_state"}, {"reason", "unknown vehicle id \"" + m.vehicle_id() + "\""}});
    spdlog::warn("planner: rejected UgvState from unknown vehicle \"{}\"", m.vehicle_id());
    return;
  }
  try {
    const UgvReport r = to_ugv_report(m, planner_.world());
    planner_.note({{"kind", "ugv_state"}, {"t_s", r.t_s}, {"edge", {m.edge_from(), m.edge_to()}}, {"offset_m", m.offset_m()},
                   {"heading_task", m.heading_task()}, {"phase", to_string(m.phase())}});
    const std::string why = planner_.on_ugv_state(r);
    if (!why.empty()) spdlog::warn("planner: rejected UgvState at t = {}: {}", m.sim_time_s(), why);
  } catch (const Error& e) {
    planner_.note({{"kind", "rejected"}, {"message", "ugv_state"}, {"reason", e.what()}});
    spdlog::warn("planner: rejected UgvState: {}", e.what());
  }
}

void PlannerNode::handle(const msg::RendezvousStatus& m) {
  if (!our_team(m.team_id(), "rendezvous_status")) return;
  if (m.vehicle_id() != opt_.mission.uav_id && m.vehicle_id() != opt_.mission.ugv_id) {
    planner_.note({{"kind", "rejected"}, {"message", "rendezvous_status"},
                   {"reason", "unknown vehicle id \"" + m.vehicle_id() + "\""}});
    return;
  }
  planner_.note(to_json(m));
  char buf[160];
  std::snprintf(buf, sizeof buf, "[planner] t = %10.2f s  rendezvous %llu: %s %s", m.sim_time_s(),
                static_cast<unsigned long long>(m.plan_id()), m.vehicle_id().c_str(), to_string(m.status()));
  progress(buf);
}

void PlannerNode::handle(const msg::RendezvousRequest& m) {
  if (!our_team(m.team_id(), "rendezvous_request")) return;
  if (m.vehicle_id() != opt_.mission.uav_id) {
    planner_.note({{"kind", "rejected"}, {"message", "rendezvous_request"},
                   {"reason", "unknown vehicle id \"" + m.vehicle_id() + "\""}});
    return;
  }
  const std::string why = planner_.on_rendezvous_request(static_cast<int>(std::min<std::uint32_t>(m.k(), 1000000u)),
                                                         m.sim_time_s(), m.energy_j(), m.reason());
  if (!why.empty()) spdlog::warn("planner: rejected RendezvousRequest: {}", why);
}

void PlannerNode::handle(const msg::MissionEvent& m) {
  if (m.source_id() == opt_.mission.planner_id) return;  // our own events
  if (!our_team(m.team_id(), "mission_event")) return;
  if (m.source_id() != opt_.mission.uav_id && m.source_id() != opt_.mission.ugv_id) {
    planner_.note({{"kind", "rejected"}, {"message", "mission_event"}, {"reason", "unknown source id \"" + m.source_id() + "\""}});
    return;
  }
  if (m.kind() == "outcome" && m.source_id() == opt_.mission.uav_id) {
    try {
      const std::string why = planner_.on_uav_outcome(to_uav_outcome(m));
      if (!why.empty()) spdlog::warn("planner: rejected the UAV's outcome: {}", why);
    } catch (const Error& e) {
      planner_.note({{"kind", "rejected"}, {"message", "mission_event"}, {"reason", e.what()}});
    }
    return;
  }
  json rec = {{"kind", "vehicle_event"}, {"source", m.source_id()}, {"event", m.kind()}, {"t_s", m.sim_time_s()},
              {"text", m.text()}};
  planner_.note(rec);
}

}  // namespace rdv::planner_node
