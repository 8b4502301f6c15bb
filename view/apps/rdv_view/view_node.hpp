#pragma once

// The DDS side of rdv_view: a read-only participant of the team (participant name
// view@TEAM, DDS-Security identity "view") that subscribes through the shared endpoint table
// (rdv/dds/lifecycle.hpp) to the announcement, the planner's mission-log records
// (rdv/mission_event, kind "log") and the vehicles' states, and feeds them to the MissionView.
// It writes nothing. Samples count only from the announced planner and vehicles of --team
// (docs/security.md); DDS callbacks post onto the io_context, where all of this runs. It runs
// the shared node lifecycle (rdv/dds/lifecycle.hpp): it reaches and watches no peer, so it is
// active at once, and it ends --linger seconds after the outcome (or on SIGINT / SIGTERM).

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <nlohmann/json.hpp>

#include "rdv/dds/dds.hpp"
#include "rdv/dds/lifecycle.hpp"
#include "rdv/view/mission_view.hpp"

namespace rdv::view_node {

struct ViewNodeOptions {
  std::string team_id = "team1";
  dds::DdsSettings dds;
  bool quiet = false;
  std::optional<double> linger_s;  ///< --linger: end this long after the outcome came (none: serve until a signal)
};

class ViewNode {
 public:
  ViewNode(boost::asio::io_context& io, view::MissionView& model, ViewNodeOptions opt, std::function<double()> wall_s);
  ~ViewNode();

  /// The run loop (the lifecycle) until --linger after the outcome or a signal; returns the
  /// exit status.
  int run();
  /// Samples dropped (another team, another sender, a malformed record), for the logs.
  std::size_t rejected() const { return rejected_; }

 private:
  void progress(const std::string& line) const;
  void reject(const std::string& what, const std::string& why);
  bool from_member(const dds::Sender& from, const std::string& member_id, const char* role) const;
  /// Mission-log records in log order (MissionEvent.seq = line number): held back while an
  /// earlier one is missing, which the planner's journal (re-sent when this reader matched it)
  /// fills; a gap still open after kGapWaitS is passed over with a warning.
  void take(std::uint64_t seq, nlohmann::json record);
  void flush();
  void ingest(const nlohmann::json& record);
  void handle(const msg::MissionAnnouncement& m, const dds::Sender& from);
  void handle(const msg::MissionEvent& m, const dds::Sender& from);
  /// A vehicle's state report (UavState, UgvState): this team's vehicle `id`, from its member.
  template <class VehicleState>
  void observe_vehicle(const VehicleState& m, const dds::Sender& from, const std::string& id, const char* role,
                       const char* what);

  view::MissionView& model_;
  ViewNodeOptions opt_;
  std::function<double()> wall_s_;
  std::string planner_id_ = "planner", uav_id_ = "uav1", ugv_id_ = "ugv1";  ///< until the announcement names them
  bool announced_ = false;       ///< a mission_announced record was ingested (from the log or the topic)
  bool outcome_reported_ = false;
  std::size_t rejected_ = 0;
  std::uint64_t next_seq_ = 1;               ///< the next mission-log line to ingest
  std::map<std::uint64_t, nlohmann::json> held_;  ///< records after a gap, by line
  boost::asio::steady_timer gap_timer_;
  bool gap_timer_armed_ = false;
  boost::asio::steady_timer linger_timer_;

  // DDS: declared last so they are destroyed first (endpoints before the participant).
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::EndpointTable> table_;
  std::unique_ptr<dds::Lifecycle> lifecycle_;
};

}  // namespace rdv::view_node
