#pragma once

// The rdv_ugv_agent process: the UGV executor with a simulated vehicle, wired to DDS on
// one Boost.Asio io_context (listener callbacks only post onto it).

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include "conversions.hpp"
#include "rdv/common/world.hpp"
#include "rdv/dds/dds.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/ugv/simulated_ugv.hpp"
#include "rdv/ugv/ugv_executor.hpp"

namespace rdv::ugv_node {

/// Paces sim time on the io_context (time scale 0: at once).
using AsioScheduler = dds::PacedScheduler<ugv::Scheduler>;

struct UgvOptions {
  Ids ids{"team1", "ugv1", "uav1"};
  double planner_wait_s = 0.0;
  bool quiet = false;
  dds::DdsSettings dds;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitPlannerLost = 3;

class UgvNode {
 public:
  UgvNode(boost::asio::io_context& io, common::Scenario scenario, UgvOptions opt);
  ~UgvNode();
  int run();

 private:
  using Input = std::variant<msg::UavState, msg::UavCommand, msg::RendezvousPlan>;
  void handle(const msg::MissionAnnouncement& m);
  void handle(const Input& in);
  void dispatch(const Input& in);
  void flush_outbox();
  void reject(const std::string& what, const std::string& why, int k);
  void quit(int code) { loop_.quit(code); }
  void progress(const std::string& line) const { loop_.progress(line); }

  boost::asio::io_context& io_;
  std::unique_ptr<common::World> world_;
  UgvOptions opt_;
  std::optional<msg::MissionAnnouncement> mission_;
  std::unique_ptr<AsioScheduler> scheduler_;
  std::unique_ptr<ugv::SimulatedUgv> vehicle_;
  std::unique_ptr<ugv::UgvExecutor> executor_;
  std::deque<Input> before_mission_;     ///< inputs received before the announcement
  std::deque<msg::UgvState> outbox_;     ///< answers waiting for the planner's reader to match
  dds::AgentLoop loop_;
  boost::asio::steady_timer outbox_timer_;
  bool origin_set_ = false;
  std::uint64_t seq_ = 0;

  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<msg::UgvState>> state_writer_;
  std::unique_ptr<dds::Writer<msg::RendezvousStatus>> status_writer_;
  std::unique_ptr<dds::Writer<msg::MissionEvent>> event_writer_;
  std::unique_ptr<dds::Reader<msg::MissionAnnouncement>> announce_reader_;
  std::unique_ptr<dds::Reader<msg::UavState>> uav_reader_;
  std::unique_ptr<dds::Reader<msg::UavCommand>> command_reader_;
  std::unique_ptr<dds::Reader<msg::RendezvousPlan>> plan_reader_;
};

}  // namespace rdv::ugv_node
