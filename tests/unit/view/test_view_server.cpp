// rdv_view's HTTP server over real loopback sockets: the page, the JSON endpoints and the
// stream; a client that stalls is dropped without holding the server, one that vanishes is
// forgotten; a port in use or a bad address is one clear error.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>

#include "rdv/view/http_server.hpp"
#include "rdv/view/view_service.hpp"

namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;

/// Runs an io_context on its own thread; `on_io` runs a function there and waits for it.
class IoThread {
 public:
  IoThread() : guard_(asio::make_work_guard(io)) {}
  void start() {
    thread_ = std::thread([this] { io.run(); });
  }
  template <class F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto fut = task.get_future();
    asio::post(io, [&task] { task(); });
    return fut.get();
  }
  ~IoThread() {
    guard_.reset();
    io.stop();
    if (thread_.joinable()) thread_.join();
  }
  asio::io_context io;

 private:
  asio::executor_work_guard<asio::io_context::executor_type> guard_;
  std::thread thread_;
};

/// One GET with Connection: close; the whole answer (status line, headers, body).
std::string get(std::uint16_t port, const std::string& target) {
  asio::io_context io;
  tcp::socket s(io);
  s.connect({asio::ip::make_address("127.0.0.1"), port});
  const std::string req = "GET " + target + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
  asio::write(s, asio::buffer(req));
  std::string out;
  boost::system::error_code ec;
  asio::read(s, asio::dynamic_buffer(out), ec);
  return out;
}
std::string body_of(const std::string& answer) { return answer.substr(answer.find("\r\n\r\n") + 4); }

std::shared_ptr<const rdv::common::World> toy() {
  return std::make_shared<const rdv::common::World>(
      rdv::common::load_scenario(std::string(RDV_SCENARIO_DIR) + "/toy.json"));
}

struct Served {
  Served() : model(toy()) {
    const auto& sc = model.world().scenario;
    model.ingest({{"kind", "mission_announced"}, {"scenario_hash", sc.hash}, {"time_scale", 0.0}, {"delta", 0.1}});
    model.ingest({{"kind", "decision"},
                  {"t_s", 0.0},
                  {"k", 0},
                  {"energy_j", 60000.0},
                  {"action", "forward_br"},
                  {"probabilities", {0.0, 1.0, 0.0, 0.0}},
                  {"ugv", {{"edge", {"n0", "n0"}}, {"offset_m", 0.0}, {"heading_task", 1}}}});
    rdv::view::ServiceOptions o;
    o.port = 0;
    o.live = false;
    service = std::make_unique<rdv::view::ViewService>(io.io, model, o, [] { return 0.0; });
    io.start();
  }
  ~Served() {
    io.on_io([this] {
      service.reset();  // on the io thread: nothing of it runs concurrently
      return 0;
    });
  }
  IoThread io;
  rdv::view::MissionView model;
  std::unique_ptr<rdv::view::ViewService> service;
};

TEST(ViewServer, ServesThePageItsAssetsAndTheState) {
  Served s;
  const auto port = s.service->port();
  ASSERT_GT(port, 0);
  EXPECT_EQ(s.service->url(), "http://127.0.0.1:" + std::to_string(port) + "/");
  const std::string page = get(port, "/");
  EXPECT_EQ(page.rfind("HTTP/1.1 200", 0), 0u) << page;
  EXPECT_NE(page.find("text/html"), std::string::npos);
  EXPECT_NE(page.find("<svg id=\"map\""), std::string::npos);
  EXPECT_NE(get(port, "/view.js").find("EventSource"), std::string::npos);
  EXPECT_NE(get(port, "/view.css").find("text/css"), std::string::npos);

  const json st = json::parse(body_of(get(port, "/api/state?t=50")));
  const auto p = s.model.uav_at(50.0);
  EXPECT_DOUBLE_EQ(st.at("uav").at("x").get<double>(), p.xy.x);
  EXPECT_DOUBLE_EQ(st.at("uav").at("y").get<double>(), p.xy.y);
  EXPECT_EQ(st.at("sim_time_s"), 50.0);
  EXPECT_EQ(st.at("replay"), true);
  EXPECT_EQ(json::parse(body_of(get(port, "/api/scene"))).at("road_nodes").size(), 5u);
  EXPECT_EQ(json::parse(body_of(get(port, "/api/log?since=1"))).size(), 1u);

  const std::string bad = get(port, "/api/state?t=soon");
  EXPECT_EQ(bad.rfind("HTTP/1.1 400", 0), 0u) << bad;
  EXPECT_NE(bad.find("t: expected a finite sim time in seconds, got \"soon\""), std::string::npos);
  EXPECT_EQ(get(port, "/api/state?t=nan").rfind("HTTP/1.1 400", 0), 0u);
  EXPECT_EQ(get(port, "/no/such/page").rfind("HTTP/1.1 404", 0), 0u);
}

TEST(ViewServer, StreamOnceSendsOneEventAndCloses) {
  Served s;
  const std::string a = get(s.service->port(), "/api/stream?once=1");
  EXPECT_NE(a.find("Content-Type: text/event-stream"), std::string::npos) << a;
  const auto at = a.find("data: ");
  ASSERT_NE(at, std::string::npos) << a;
  const json m = json::parse(a.substr(at + 6, a.find("\n\n", at) - at - 6));
  EXPECT_EQ(m.at("records").size(), 2u);
  EXPECT_EQ(m.at("records_total"), 2u);
  EXPECT_EQ(m.at("live"), false);
  EXPECT_EQ(m.at("state").at("decisions"), 1);
}

TEST(HttpServer, AStalledStreamClientIsDroppedAndOthersAreStillServed) {
  IoThread io;
  rdv::view::ServerLimits limits;
  limits.max_queued = 8;
  limits.max_queued_bytes = 1u << 20;
  std::atomic<std::uint64_t> stream_id{0};
  auto server = std::make_unique<rdv::view::HttpServer>(
      io.io, "127.0.0.1", 0, [](const rdv::view::HttpRequest&) { return rdv::view::HttpReply{200, "text/plain", "ok"}; },
      "/stream",
      [&](std::uint64_t id, const rdv::view::HttpRequest&) {
        stream_id = id;
        return true;
      },
      limits);
  io.start();
  const auto port = server->port();

  // A client that opens the stream and then never reads (a small receive buffer).
  asio::io_context cio;
  tcp::socket stalled(cio);
  stalled.open(tcp::v4());
  stalled.set_option(asio::socket_base::receive_buffer_size(4096));
  stalled.connect({asio::ip::make_address("127.0.0.1"), port});
  asio::write(stalled, asio::buffer(std::string("GET /stream HTTP/1.1\r\nHost: x\r\n\r\n")));
  ASSERT_TRUE([&] {
    for (int i = 0; i < 400 && stream_id == 0; ++i) std::this_thread::sleep_for(5ms);
    return stream_id != 0;
  }());
  // Pushing 64 KiB events faster than anyone reads: each push returns at once; once the
  // kernel buffers are full the queue fills and the client is dropped.
  const std::string big(64 * 1024, 'x');
  const auto t0 = std::chrono::steady_clock::now();
  int accepted = 0;
  for (int i = 0; i < 2000; ++i) {
    const bool ok = io.on_io([&] { return server->push(stream_id, big); });
    if (!ok) break;
    ++accepted;
  }
  const double push_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(accepted, 2000) << "the stalled client was never dropped";
  EXPECT_EQ(io.on_io([&] { return server->dropped_slow(); }), 1u);
  EXPECT_TRUE(io.on_io([&] { return server->streams().empty(); }));
  EXPECT_LT(push_s, 20.0);
  std::printf("[stall] %d events of 64 KiB queued before the stalled client was dropped (%.3f s)\n", accepted, push_s);
  // The server goes on answering.
  EXPECT_NE(get(port, "/anything").find("ok"), std::string::npos);
  io.on_io([&] {
    server->close();
    return 0;
  });
}

TEST(HttpServer, AVanishedStreamClientIsForgotten) {
  IoThread io;
  std::atomic<int> opened{0};
  auto server = std::make_unique<rdv::view::HttpServer>(
      io.io, "127.0.0.1", 0, [](const rdv::view::HttpRequest&) { return std::nullopt; }, "/stream",
      [&](std::uint64_t, const rdv::view::HttpRequest&) {
        ++opened;
        return true;
      });
  io.start();
  {
    asio::io_context cio;
    tcp::socket c(cio);
    c.connect({asio::ip::make_address("127.0.0.1"), server->port()});
    asio::write(c, asio::buffer(std::string("GET /stream HTTP/1.1\r\nHost: x\r\n\r\n")));
    for (int i = 0; i < 400 && opened == 0; ++i) std::this_thread::sleep_for(5ms);
    ASSERT_EQ(opened, 1);
    EXPECT_EQ(io.on_io([&] { return server->streams().size(); }), 1u);
  }  // the client closes its socket
  bool gone = false;
  for (int i = 0; i < 400 && !gone; ++i) {
    std::this_thread::sleep_for(5ms);
    gone = io.on_io([&] { return server->streams().empty(); });
  }
  EXPECT_TRUE(gone);
  EXPECT_EQ(get(server->port(), "/x").rfind("HTTP/1.1 404", 0), 0u);
  io.on_io([&] {
    server->close();
    return 0;
  });
}

TEST(HttpServer, PortInUseAndBadAddressAreOneClearError) {
  asio::io_context io;
  rdv::view::HttpServer first(io, "127.0.0.1", 0, [](const rdv::view::HttpRequest&) { return std::nullopt; }, "", {});
  const auto port = first.port();
  try {
    rdv::view::HttpServer second(io, "127.0.0.1", port, [](const rdv::view::HttpRequest&) { return std::nullopt; }, "", {});
    FAIL() << "bound a port in use";
  } catch (const rdv::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot listen on 127.0.0.1:" + std::to_string(port) + ": Address already in use");
  }
  try {
    rdv::view::HttpServer bad(io, "127.0.0.300", 0, [](const rdv::view::HttpRequest&) { return std::nullopt; }, "", {});
    FAIL() << "bound a bad address";
  } catch (const rdv::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--bind 127.0.0.300: not an IP address");
  }
}

TEST(HttpRequest, QueryParametersAreDecoded) {
  rdv::view::HttpRequest r{"/api/state", "t=12.5&name=a%20b+c&flag"};
  EXPECT_EQ(r.param("t"), "12.5");
  EXPECT_EQ(r.param("name"), "a b c");
  EXPECT_EQ(r.param("flag"), "");
  EXPECT_FALSE(r.param("x").has_value());
}

}  // namespace
