#pragma once

// The rdv_planner process: MissionPlanner wired to DDS on one Boost.Asio io_context. DDS
// listener callbacks only convert nothing and post the sample onto the io_context; all
// mission work runs on the io_context thread.

#include <chrono>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include "conversions.hpp"
#include "rdv/dds/dds.hpp"
#include "rdv/dds/node_support.hpp"

namespace rdv::planner_node {

struct PlannerOptions {
  MissionConfig mission;
  std::string out_dir = ".";      ///< mission_log.jsonl, summary.json, map/
  double timeout_s = 0.0;         ///< wall-clock limit of the mission (0: none)
  bool quiet = false;             ///< no progress lines on stdout
  dds::DdsSettings dds;
};

/// Exit codes of rdv_planner.
inline constexpr int kExitMissionRan = 0;      ///< completed or uav_depleted
inline constexpr int kExitError = 1;           ///< bad input, DDS failure
inline constexpr int kExitMissionAborted = 2;  ///< ugv_lost, uav lost, timeout

class PlannerNode {
 public:
  PlannerNode(boost::asio::io_context& io, PlannerOptions opt, std::shared_ptr<const planner::Policy> policy);
  ~PlannerNode();

  /// Announces the mission, runs it to an outcome, writes the summary; returns the exit code.
  int run();

 private:
  void log(nlohmann::json record);
  void progress(const std::string& line);
  void check_ready();
  void announce(msg::MissionState state);
  void on_finished(const nlohmann::json& summary);
  bool our_team(const std::string& team, const char* topic);

  void handle(const msg::UavState& m);
  void handle(const msg::UgvState& m);
  void handle(const msg::RendezvousStatus& m);
  void handle(const msg::RendezvousRequest& m);
  void handle(const msg::MissionEvent& m);

  boost::asio::io_context& io_;
  PlannerOptions opt_;
  std::shared_ptr<const planner::Policy> policy_;
  MissionPlanner planner_;
  std::ofstream log_file_;
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point running_since_;
  boost::asio::steady_timer ready_timer_;
  boost::asio::steady_timer timeout_timer_;
  bool running_ = false;
  bool done_ = false;
  int exit_code_ = kExitError;
  std::uint64_t seq_ = 0;
  msg::MissionState last_state_ = msg::MISSION_ANNOUNCED;

  // DDS: declared last so they are destroyed first (endpoints before the participant).
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<msg::MissionAnnouncement>> announce_writer_;
  std::unique_ptr<dds::Writer<msg::UavCommand>> command_writer_;
  std::unique_ptr<dds::Writer<msg::RendezvousPlan>> plan_writer_;
  std::unique_ptr<dds::Writer<msg::MissionEvent>> event_writer_;
  std::unique_ptr<dds::Reader<msg::UavState>> uav_reader_;
  std::unique_ptr<dds::Reader<msg::UgvState>> ugv_reader_;
  std::unique_ptr<dds::Reader<msg::RendezvousStatus>> status_reader_;
  std::unique_ptr<dds::Reader<msg::RendezvousRequest>> request_reader_;
  std::unique_ptr<dds::Reader<msg::MissionEvent>> mission_event_reader_;
  /// Asserts the announcement writer's MANUAL_BY_TOPIC liveliness (the agents watch it).
  std::unique_ptr<dds::LivelinessHeartbeat> heartbeat_;
};

}  // namespace rdv::planner_node
