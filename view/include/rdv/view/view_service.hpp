#pragma once

// What rdv_view serves (docs/view.md): the page and its assets (embedded at build time from
// view/web/), the JSON endpoints over the MissionView, and the live stream of server-sent
// events, one message per tick and stream client. No DDS: the live node and the replay both
// feed the same MissionView and serve it through this.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <nlohmann/json.hpp>

#include "rdv/view/http_server.hpp"
#include "rdv/view/mission_view.hpp"

namespace rdv::view {

struct ServiceOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 8765;      ///< 0: any free port
  double tick_s = 0.1;            ///< stream period [s of wall time]
  bool live = true;               ///< a live mission (false: --replay of a mission log)
  std::size_t max_records_per_message = 500;
  ServerLimits limits;
};

class ViewService {
 public:
  /// Serves `model` (which must outlive this); `wall_s` reads the wall clock the model's
  /// records were stamped with. Throws InputError when the address cannot be listened on.
  ViewService(boost::asio::io_context& io, const MissionView& model, ServiceOptions options, std::function<double()> wall_s);
  ~ViewService();

  /// "http://127.0.0.1:PORT/".
  std::string url() const;
  std::uint16_t port() const { return server_->port(); }
  /// Stops the ticks and closes every connection.
  void close();

  /// The sim time shown now: the live mission's clock, or the end of a replayed one.
  double now_s() const;
  /// The stream message for a client whose next record is `cursor` (advanced past the records it carries).
  nlohmann::json tick_message(std::size_t& cursor) const;
  /// The answer to a plain GET (exposed for tests).
  std::optional<HttpReply> handle(const HttpRequest& r) const;

 private:
  struct Client {
    std::size_t cursor = 0;
    bool once = false;  ///< one message per connection (the browser reconnects): for headless browsers
  };
  bool live() const { return options_.live && !model_.finished(); }
  void send(std::uint64_t id);
  void schedule();

  boost::asio::io_context& io_;
  const MissionView& model_;
  ServiceOptions options_;
  std::function<double()> wall_s_;
  std::map<std::uint64_t, Client> clients_;
  std::unique_ptr<HttpServer> server_;
  boost::asio::steady_timer timer_;
  bool closed_ = false;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);  ///< handlers still queued after destruction see it expired
};

}  // namespace rdv::view
