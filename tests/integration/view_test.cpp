// rdv_view beside a real paced mission (three processes over Fast DDS, UDP loopback), read by
// headless Chromium (Debian's chromium) while the vehicles fly: the markers' positions in the
// page's DOM and /api/state must be where the final mission log puts the vehicles at the sim
// time they are shown for; after the mission the page shows the outcome. The screenshot is kept
// under build/test-artifacts/view/.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <optional>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "mission_fixture.hpp"
#include "rdv/view/mission_view.hpp"

namespace {

using namespace rdv::itest;

/// The chromium executable on PATH (launch_scripts/setup.sh installs Debian's chromium).
std::string chromium() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin";
  std::size_t pos = 0;
  while (pos <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', pos), dirs.size());
    const fs::path p = fs::path(dirs.substr(pos, end - pos)) / "chromium";
    if (::access(p.c_str(), X_OK) == 0) return p.string();
    pos = end + 1;
  }
  return {};
}

/// Headless Chromium on `url` with `action` (--dump-dom, --screenshot=FILE); virtual time
/// lets the page run 3 s (its stream reconnects after each message: ?once=1).
std::vector<std::string> browser(const std::string& url, const std::string& action, const fs::path& profile) {
  return {chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
          "--user-data-dir=" + profile.string(), "--virtual-time-budget=3000", "--window-size=1400,900", action,
          url + "?once=1"};
}

/// GET http://127.0.0.1:port/target with a plain socket; the body ("" on any failure).
std::string http_get(int port, const std::string& target) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return {};
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
    const std::string req = "GET " + target + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
    if (::send(fd, req.data(), req.size(), 0) == static_cast<ssize_t>(req.size())) {
      char buf[8192];
      ssize_t n;
      while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  const auto body = out.find("\r\n\r\n");
  return body == std::string::npos ? std::string() : out.substr(body + 4);
}

/// One attribute of the first element with id="id" in a dumped DOM.
std::string attribute(const std::string& dom, const std::string& id, const std::string& name) {
  std::smatch tag;
  if (!std::regex_search(dom, tag, std::regex("<[a-z]+ [^>]*id=\"" + id + "\"[^>]*>"))) return {};
  const std::string t = tag.str();
  std::smatch value;
  if (!std::regex_search(t, value, std::regex(" " + name + "=\"([^\"]*)\""))) return {};
  return value[1];
}

struct Shown {
  double t = 0, uav_x = 0, uav_y = 0, ugv_x = 0, ugv_y = 0;
  bool pending = true;
};

Shown shown_in(const std::string& dom) {
  Shown s;
  s.t = std::stod(attribute(dom, "uav", "data-sim-time"));
  s.uav_x = std::stod(attribute(dom, "uav", "data-x"));
  s.uav_y = std::stod(attribute(dom, "uav", "data-y"));
  s.ugv_x = std::stod(attribute(dom, "ugv", "data-x"));
  s.ugv_y = std::stod(attribute(dom, "ugv", "data-y"));
  s.pending = attribute(dom, "uav", "data-pending") == "true";
  EXPECT_EQ(attribute(dom, "ugv", "data-sim-time"), attribute(dom, "uav", "data-sim-time"));
  return s;
}

/// The UAV's place at `t` by its own reports alone: between two consecutive uav_state records
/// of the mission log (every phase change: leaving a task node, landing at the meeting point,
/// charging, leaving it, ...) it flies straight at constant speed or stands still.
std::optional<rdv::common::Vec2> uav_by_reports(const std::vector<json>& log, double t) {
  const json* before = nullptr;
  for (const json& r : log) {
    if (r.value("kind", "") != "uav_state") continue;
    const double tr = r.at("t_s").get<double>();
    if (tr <= t) {
      before = &r;
      continue;
    }
    if (!before) return std::nullopt;
    const double t0 = before->at("t_s").get<double>();
    const double f = tr > t0 ? (t - t0) / (tr - t0) : 1.0;
    return rdv::common::Vec2{before->at("x").get<double>() + f * (r.at("x").get<double>() - before->at("x").get<double>()),
                             before->at("y").get<double>() + f * (r.at("y").get<double>() - before->at("y").get<double>())};
  }
  return std::nullopt;
}

TEST(View, ChromiumSeesAPacedMissionWhereTheLogPutsTheVehicles) {
  const std::string browser_exe = chromium();
  ASSERT_FALSE(browser_exe.empty()) << "chromium is not on PATH (launch_scripts/setup.sh installs Debian's chromium)";
  // Toy, seed 1 (rendezvous at tour nodes 1 and 2), paced at 25x: 1373 s of sim time in 55 s.
  constexpr double kScale = 25.0;
  MissionSpec sp = spec("toy", 1, kScale);
  sp.timeout_s = 240.0;
  Mission m(sp);
  const fs::path artefacts = fs::path(RDV_TEST_ARTIFACTS_DIR);
  fs::create_directories(artefacts);

  Child view("view", {RDV_VIEW_EXE, "--scenario", scenario("toy"), "--team", m.team(), "--domain", std::to_string(m.domain()),
                      "--lease", std::to_string(kLease), "--port", "0"},
             m.dir());
  ASSERT_TRUE(wait_until([&] { return view.output_contains("rdv_view: http://127.0.0.1:"); }, 30s)) << view.output();
  std::smatch u;
  const std::string out = view.output();
  ASSERT_TRUE(std::regex_search(out, u, std::regex("rdv_view: (http://127\\.0\\.0\\.1:([0-9]+)/)")));
  const std::string url = u[1];
  const int port = std::stoi(u[2]);
  std::printf("[view] %s\n", url.c_str());

  m.start_all();
  ASSERT_TRUE(wait_until([&] { return m.log_count("decision") >= 1; }, 60s)) << m.planner->output();

  // While Chromium renders, /api/state is sampled five times a second.
  std::vector<json> api;
  auto run_browser = [&](const std::string& name, const std::string& action) {
    Child c(name, browser(url, action, m.dir() / "chromium-profile"), m.dir());
    const auto deadline = Clock::now() + 90s;
    while (!c.exited() && Clock::now() < deadline) {
      const std::string body = http_get(port, "/api/state");
      if (!body.empty()) api.push_back(json::parse(body));
      std::this_thread::sleep_for(200ms);  // the sampling period, not a wait for an event
    }
    const auto rc = c.wait_exit(1s);
    EXPECT_TRUE(rc.has_value() && *rc == 0) << name << ": " << c.output().substr(0, 2000);
    return c.output();
  };
  const auto t_dom = Clock::now();
  std::string dom = run_browser("chromium-dom", "--dump-dom");
  const double dom_wall = std::chrono::duration<double>(Clock::now() - t_dom).count();
  // A moment waiting on a decision (the vehicles' course may change in hindsight) is not
  // checked: read the page again (rare: the planner answers within milliseconds).
  for (int again = 0; again < 2 && attribute(dom, "uav", "data-pending") == "true"; ++again)
    dom = run_browser("chromium-dom-again", "--dump-dom");
  const fs::path shot = artefacts / "view-live.png";
  fs::remove(shot);
  run_browser("chromium-shot", "--screenshot=" + shot.string());
  const bool live_at_shot = !m.log_has_kind("outcome");

  m.expect_clean_exit(180s);
  const fs::path shot_end = artefacts / "view-outcome.png";
  fs::remove(shot_end);
  const std::string dom_end = run_browser("chromium-dom-end", "--dump-dom");
  run_browser("chromium-shot-end", "--screenshot=" + shot_end.string());

  // The reference: the final mission log.
  const auto log = m.mission_log();
  auto world = std::make_shared<const rdv::common::World>(rdv::common::load_scenario(scenario("toy")));
  rdv::view::MissionView ref(world);
  for (const auto& r : log) ref.ingest(r);
  ASSERT_TRUE(ref.finished());
  const auto& sc = world->scenario;
  // The page glides each marker from the state at t0 to the state one tick later (0.1 s of
  // wall time = 0.1 x kScale s of sim time): on a path of speed v the chord stays within
  // v x 0.1 x kScale of it; the DOM rounds to 1 mm.
  const double tick_sim = 0.1 * kScale;
  const double tol_uav = std::max(sc.uav.speed_be_mps, sc.uav.speed_br_mps) * tick_sim + 0.002;
  const double tol_ugv = sc.ugv.speed_mps * tick_sim + 0.002;

  // 1. The page read during the mission.
  std::smatch mode;
  ASSERT_TRUE(std::regex_search(dom, mode, std::regex("<body data-mode=\"([a-z]+)\""))) << dom.substr(0, 2000);
  EXPECT_EQ(mode[1], "live") << "the page was read after the mission (the browser took " << dom_wall << " s)";
  const Shown s = shown_in(dom);
  EXPECT_FALSE(s.pending);
  const auto uav = ref.uav_at(s.t).xy;
  const auto ugv = ref.ugv_at(s.t).xy;
  std::printf("[view] page at sim time %.3f s (browser %.1f s): UAV (%.1f, %.1f) vs log (%.1f, %.1f), UGV (%.1f, %.1f) vs "
              "log (%.1f, %.1f); tolerance %.1f m / %.1f m\n",
              s.t, dom_wall, s.uav_x, s.uav_y, uav.x, uav.y, s.ugv_x, s.ugv_y, ugv.x, ugv.y, tol_uav, tol_ugv);
  EXPECT_GT(s.t, 0.0);
  EXPECT_LT(s.t, *ref.end_time());
  EXPECT_LE(std::hypot(s.uav_x - uav.x, s.uav_y - uav.y), tol_uav);
  EXPECT_LE(std::hypot(s.ugv_x - ugv.x, s.ugv_y - ugv.y), tol_ugv);
  // The UAV by its own reports alone (independent of the view's rules).
  const auto reported = uav_by_reports(log, s.t);
  ASSERT_TRUE(reported.has_value());
  EXPECT_LE(std::hypot(s.uav_x - reported->x, s.uav_y - reported->y), tol_uav);

  // 2. /api/state during the mission: exact where nothing was pending.
  int checked = 0;
  double worst_uav = 0, worst_ugv = 0, worst_reported = 0;
  for (const json& a : api) {
    if (!a.at("live").get<bool>() || a.at("pending").get<bool>()) continue;
    const double t = a.at("sim_time_s").get<double>();
    const auto pu = ref.uav_at(t).xy;
    const auto pg = ref.ugv_at(t).xy;
    worst_uav = std::max(worst_uav, std::hypot(a["uav"]["x"].get<double>() - pu.x, a["uav"]["y"].get<double>() - pu.y));
    worst_ugv = std::max(worst_ugv, std::hypot(a["ugv"]["x"].get<double>() - pg.x, a["ugv"]["y"].get<double>() - pg.y));
    if (const auto r = uav_by_reports(log, t))
      worst_reported = std::max(worst_reported, std::hypot(a["uav"]["x"].get<double>() - r->x, a["uav"]["y"].get<double>() - r->y));
    ++checked;
  }
  std::printf("[view] /api/state: %d live samples checked of %zu; worst UAV %.2e m, UGV %.2e m, UAV vs its reports %.2e m\n",
              checked, api.size(), worst_uav, worst_ugv, worst_reported);
  EXPECT_GE(checked, 10);
  EXPECT_LE(worst_uav, 1e-6);
  EXPECT_LE(worst_ugv, 1e-6);
  EXPECT_LE(worst_reported, 1e-6);

  // 3. The view received the whole mission log (the planner re-sends its journal to a reader
  // that matches late), and the page after the mission shows the outcome, in replay mode.
  json last;
  EXPECT_TRUE(wait_until(
      [&] {
        last = json::parse(http_get(port, "/api/state"));
        return last.at("records").get<std::size_t>() >= log.size();
      },
      10s))
      << last.dump();
  EXPECT_EQ(last.at("records").get<std::size_t>(), log.size());
  EXPECT_EQ(last.at("decisions"), m.summary().at("decisions"));
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 20000u);
  std::printf("[view] screenshot during the mission%s: %s\n", live_at_shot ? "" : " (taken as it ended)", shot.c_str());
  std::printf("[view] screenshot after the mission: %s\n", shot_end.c_str());
  const std::string outcome = m.summary().at("outcome").get<std::string>();
  EXPECT_EQ(outcome, "completed");
  ASSERT_TRUE(std::regex_search(dom_end, mode, std::regex("<body data-mode=\"([a-z]+)\"")));
  EXPECT_EQ(mode[1], "replay");
  EXPECT_EQ(attribute(dom_end, "outcome", "data-outcome"), outcome);
  EXPECT_NE(dom_end.find("completed · total time"), std::string::npos);
  const Shown end = shown_in(dom_end);
  EXPECT_NEAR(end.t, *ref.end_time(), 1e-3);
  EXPECT_NEAR(end.uav_x, sc.tour_point(sc.legs()).x, 1e-3);
  EXPECT_NEAR(end.uav_y, sc.tour_point(sc.legs()).y, 1e-3);

  view.signal(SIGTERM);
  const auto rc = view.wait_exit(10s);
  ASSERT_TRUE(rc.has_value()) << view.output();
  EXPECT_EQ(*rc, 130) << view.output();  // kExitSignal
}

/// rdv_view (with `view_extra`) beside a mission `sp`: the view receives every record of the
/// mission log, once, and the outcome.
void expect_view_reads_the_whole_log(const MissionSpec& sp, const std::vector<std::string>& view_extra) {
  Mission m(sp);
  std::vector<std::string> args{RDV_VIEW_EXE, "--scenario", scenario("toy"), "--team", m.team(), "--domain",
                                std::to_string(m.domain()), "--lease", std::to_string(kLease), "--port", "0"};
  args.insert(args.end(), view_extra.begin(), view_extra.end());
  Child view("view", args, m.dir());
  ASSERT_TRUE(wait_until([&] { return view.output_contains("rdv_view: http://127.0.0.1:"); }, 30s)) << view.output();
  std::smatch u;
  const std::string out = view.output();
  ASSERT_TRUE(std::regex_search(out, u, std::regex("127\\.0\\.0\\.1:([0-9]+)/")));
  const int port = std::stoi(u[1]);
  // The vehicles only once the view holds the planner's announcement: the event-driven mission
  // takes less time than the secure handshake, and a record published before the view's reader
  // matched and after the planner exited can reach no one (docs/view.md).
  m.start_planner();
  ASSERT_TRUE(wait_until([&] { return view.output_contains(" announced"); }, 30s)) << view.output();
  m.start_uav();
  m.start_ugv();
  m.expect_clean_exit();
  const std::size_t lines = m.mission_log().size();
  json st;
  EXPECT_TRUE(wait_until(
      [&] {
        st = json::parse(http_get(port, "/api/state"));
        return st.at("records").get<std::size_t>() >= lines;
      },
      10s))
      << st.dump();
  EXPECT_EQ(st.at("records").get<std::size_t>(), lines);
  EXPECT_EQ(st.at("outcome").at("outcome"), m.summary().at("outcome"));
  EXPECT_TRUE(view.output_contains("rdv_view: outcome completed")) << view.output();
}

TEST(View, WithDdsSecurityItReadsTheWholeLogAsTheViewIdentity) {
  MissionSpec sp = spec("toy", 1);
  const fs::path cred = credentials(test_team());
  for (auto* extra : {&sp.planner_extra, &sp.agent_extra}) *extra = {"--security", cred.string()};
  expect_view_reads_the_whole_log(sp, {"--security", cred.string()});
}

TEST(View, InRos2NamingItReadsTheWholeLog) {
  MissionSpec sp = spec("toy", 2);
  sp.all_extra = {"--ros2"};
  expect_view_reads_the_whole_log(sp, {"--ros2"});
}

TEST(View, ReplaysAMissionLogAndRefusesAMalformedOne) {
  Mission m(spec("toy", 1));
  m.start_all();
  m.expect_clean_exit();
  const fs::path log = m.dir() / "mission_log.jsonl";
  Child view("view-replay", {RDV_VIEW_EXE, "--scenario", scenario("toy"), "--replay", log.string(), "--port", "0"}, m.dir());
  ASSERT_TRUE(wait_until([&] { return view.output_contains("records)"); }, 30s)) << view.output();
  std::smatch u;
  const std::string out = view.output();
  ASSERT_TRUE(std::regex_search(out, u, std::regex("http://127\\.0\\.0\\.1:([0-9]+)/")));
  const int port = std::stoi(u[1]);
  const json end = json::parse(http_get(port, "/api/state"));
  EXPECT_EQ(end.at("live"), false);
  EXPECT_EQ(end.at("outcome").at("outcome"), m.summary().at("outcome"));
  EXPECT_NEAR(end.at("sim_time_s").get<double>(), m.summary().at("total_time_s").get<double>(), 1e-9);
  const json mid = json::parse(http_get(port, "/api/state?t=10"));
  EXPECT_TRUE(mid.at("outcome").is_null());
  EXPECT_EQ(mid.at("decisions"), 1);
  view.signal(SIGINT);
  ASSERT_TRUE(view.wait_exit(10s).has_value());

  // A line that is not a record: one clear line naming it, exit 1.
  const fs::path bad = m.dir() / "bad_log.jsonl";
  {
    std::ofstream f(bad);
    f << read_file(log).substr(0, read_file(log).find('\n') + 1) << "{\"kind\": \"decision\", \"t_s\": \"later\"}\n";
  }
  std::string msg;
  EXPECT_EQ(run("view-bad", {RDV_VIEW_EXE, "--scenario", scenario("toy"), "--replay", bad.string(), "--port", "0"}, m.dir(), &msg), 1);
  EXPECT_NE(msg.find("rdv_view: error: " + bad.string() + " line 2 (decision): \"t_s\": expected a finite number"),
            std::string::npos)
      << msg;
  // A port in use: one clear line, exit 1.
  Child holder("view-holder", {RDV_VIEW_EXE, "--scenario", scenario("toy"), "--replay", log.string(), "--port", "0"}, m.dir());
  ASSERT_TRUE(wait_until([&] { return holder.output_contains("records)"); }, 30s));
  std::smatch hp;
  const std::string hout = holder.output();
  ASSERT_TRUE(std::regex_search(hout, hp, std::regex("127\\.0\\.0\\.1:([0-9]+)/")));
  EXPECT_EQ(run("view-busy", {RDV_VIEW_EXE, "--scenario", scenario("toy"), "--replay", log.string(), "--port", hp[1]}, m.dir(), &msg),
            1);
  EXPECT_NE(msg.find("rdv_view: error: cannot listen on 127.0.0.1:" + std::string(hp[1]) + ": Address already in use"),
            std::string::npos)
      << msg;
}

}  // namespace
