#pragma once

// The rdv_uav_agent process: the UAV mission executor with a simulated vehicle, wired to
// DDS on one Boost.Asio io_context (listener callbacks only post onto it).

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include "conversions.hpp"
#include "rdv/common/scenario.hpp"
#include "rdv/dds/dds.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/uav/mission_executor.hpp"
#include "rdv/uav/simulated_uav.hpp"

namespace rdv::uav_node {

/// Paces sim time on the io_context: time scale 0 posts at once (event-driven), x > 0 fires
/// at origin + t / x of wall time.
using AsioScheduler = dds::PacedScheduler<uav::Scheduler>;

struct UavOptions {
  Ids ids{"team1", "uav1"};
  double request_rendezvous_below_soc = 0.0;  ///< ask for a rendezvous below this state of charge (0: never)
  double planner_wait_s = 0.0;                ///< give up when no planner announces within this time (0: wait)
  bool quiet = false;
  dds::DdsSettings dds;
};

class UavNode {
 public:
  UavNode(boost::asio::io_context& io, common::Scenario scenario, UavOptions opt);
  ~UavNode();
  int run();

 private:
  void handle(const msg::MissionAnnouncement& m);
  void handle(const msg::UavCommand& m);
  void try_start();
  void start();
  void publish(const uav::StateReport& s);
  void event(const std::string& kind, const std::string& text, double t_s, int k, const nlohmann::json& payload = {});
  void quit(int code) { loop_.quit(code); }
  void progress(const std::string& line) const { loop_.progress(line); }

  boost::asio::io_context& io_;
  common::Scenario sc_;
  UavOptions opt_;
  std::optional<msg::MissionAnnouncement> mission_;
  std::unique_ptr<AsioScheduler> scheduler_;
  std::unique_ptr<uav::SimulatedUav> vehicle_;
  std::unique_ptr<uav::MissionExecutor> executor_;
  dds::AgentLoop loop_;
  boost::asio::steady_timer start_timer_;
  bool started_ = false;
  std::uint64_t seq_ = 0;
  std::uint64_t rendezvous_plan_id_ = 0;  ///< of the rendezvous under way (its command's plan_id)
  std::map<std::uint64_t, std::chrono::steady_clock::time_point> sent_at_;  ///< request id -> wall time sent
  std::vector<double> round_trip_s_;

  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<msg::UavState>> state_writer_;
  std::unique_ptr<dds::Writer<msg::RendezvousStatus>> status_writer_;
  std::unique_ptr<dds::Writer<msg::RendezvousRequest>> request_writer_;
  std::unique_ptr<dds::Writer<msg::MissionEvent>> event_writer_;
  std::unique_ptr<dds::Reader<msg::MissionAnnouncement>> announce_reader_;
  std::unique_ptr<dds::Reader<msg::UavCommand>> command_reader_;
};

/// Median and 99th percentile of `v` (nearest rank), in the same unit.
std::pair<double, double> median_p99(std::vector<double> v);

}  // namespace rdv::uav_node
