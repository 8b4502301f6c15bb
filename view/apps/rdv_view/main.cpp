// rdv_view: the live mission view, a read-only web page of a mission (docs/view.md). Live: it
// subscribes to the team's topics like any other participant; --replay: it reads a mission log
// and needs no DDS. Either way it serves the page, /api/state and the stream on --bind:--port.
//
// Live, it runs the shared node lifecycle (ViewNode::run, rdv/dds/lifecycle.hpp) like the
// mission's processes. A replay is exempt: it has no DDS participant, no peers and no wait to
// bound, so it serves on the bare io_context until SIGINT / SIGTERM; both share the process
// plumbing of rdv/dds/node_support.hpp (StopOnSignal, guarded_main).
#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "rdv/common/cli_checks.hpp"
#include "rdv/common/error.hpp"
#include "rdv/dds/cli_options.hpp"
#include "rdv/dds/node_support.hpp"
#include "rdv/view/mission_view.hpp"
#include "rdv/view/view_service.hpp"
#include "view_node.hpp"

namespace {

double wall_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

/// Every line of a mission log into the model; a malformed line is an error naming it, except
/// a last line without its newline (a log being written, or cut by a crash), which is skipped.
void replay(const std::string& file, rdv::view::MissionView& model) {
  std::ifstream in(file);
  if (!in) throw rdv::InputError("--replay " + file + ": cannot read the mission log");
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const bool last_without_newline = in.eof();
    try {
      model.ingest(rdv::view::parse_record(line, file + " line " + std::to_string(n)));
    } catch (const rdv::view::RecordError& e) {
      if (!last_without_newline) throw;
      std::fprintf(stderr, "rdv_view: skipped the unfinished last line of %s: %s\n", file.c_str(), e.what());
    }
  }
  if (n == 0) throw rdv::InputError("--replay " + file + ": the mission log is empty");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rdv_view: a live web view of a distributed UAV-UGV mission (read-only DDS participant), or the replay of a mission log"};
  std::string scenario_file;
  std::string replay_file;
  rdv::view_node::ViewNodeOptions opt;
  rdv::view::ServiceOptions service;
  rdv::dds::ProcessCliOptions dds_cli;
  app.add_option("--scenario", scenario_file, "Scenario JSON file of the mission")->required();
  app.add_option("--replay", replay_file, "Replay this mission_log.jsonl (no DDS)")->check(CLI::ExistingFile);
  app.add_option("--team", opt.team_id, "Team id of the mission to watch")->check(rdv::common::identifier())->capture_default_str();
  app.add_option("--bind", service.bind, "Address the web server listens on")->capture_default_str();
  app.add_option("--port", service.port, "TCP port of the web server (0: any free port)")->capture_default_str();
  app.add_option("--linger", opt.linger_s,
                 "Exit this many seconds after the mission's outcome came (default: serve the replay until interrupted)")
      ->check(rdv::dds::finite_in(0.0, rdv::dds::kMaxWaitS));
  rdv::dds::add_process_options(app, opt.dds, dds_cli);
  app.add_flag("--quiet", opt.quiet, "No progress lines (the URL line is always printed)");
  if (const int rc = rdv::dds::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return rdv::dds::guarded_main("rdv_view", [&] {
    rdv::dds::apply_process_options(dds_cli, opt.dds, "rdv_view");
    auto world = std::make_shared<const rdv::common::World>(rdv::common::load_scenario(scenario_file));
    rdv::view::MissionView model(world);
    service.live = replay_file.empty();
    if (!service.live) replay(replay_file, model);

    boost::asio::io_context io;
    rdv::dds::StopOnSignal signals(io);
    rdv::view::ViewService server(io, model, service, wall_s);
    std::unique_ptr<rdv::view_node::ViewNode> node;
    if (service.live) node = std::make_unique<rdv::view_node::ViewNode>(io, model, opt, wall_s);
    std::printf("rdv_view: %s\n", server.url().c_str());
    if (!opt.quiet)
      std::printf("rdv_view: %s\n", service.live ? ("watching team " + opt.team_id + " on DDS domain " +
                                                    std::to_string(opt.dds.domain_id))
                                                       .c_str()
                                                 : ("replaying " + replay_file + " (" + std::to_string(model.record_count()) +
                                                    " records)")
                                                       .c_str());
    std::fflush(stdout);

    int rc = rdv::dds::kExitOk;
    if (node)
      rc = node->run();
    else
      io.run();
    server.close();
    return signals.exit_code(rc);
  });
}
