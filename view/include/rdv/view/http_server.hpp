#pragma once

// The HTTP server of rdv_view (Boost.Beast on the caller's io_context, one thread): GET only,
// every answer made by a handler, plus server-sent-event streams that the owner feeds with
// push(). Nothing here blocks the io_context: every write is asynchronous, and a stream
// client that does not keep up (more than ServerLimits::max_queued messages or max_queued_bytes
// waiting) is disconnected, so a stalled or vanished browser never holds the process.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/io_context.hpp>

namespace rdv::view {

/// One answer: status, content type, body.
struct HttpReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

/// A GET request as the handlers see it: the path and its query parameters.
struct HttpRequest {
  std::string path;   ///< "/api/state"
  std::string query;  ///< "t=12.5" (without '?')
  /// The value of query parameter `name` (URL-decoded), if present.
  std::optional<std::string> param(const std::string& name) const;
};

struct ServerLimits {
  std::size_t max_queued = 64;                 ///< stream messages waiting per client
  std::size_t max_queued_bytes = 8u << 20;     ///< their bytes
  std::size_t max_clients = 64;                ///< open connections (more are refused with 503)
  double request_timeout_s = 10.0;             ///< reading a request / writing an answer
};

class HttpServer {
 public:
  /// Answers a plain GET (nullopt: 404).
  using Handler = std::function<std::optional<HttpReply>(const HttpRequest&)>;
  /// A new stream client on `path` (e.g. "/api/stream"): its id, the request; returns false to refuse (404).
  using StreamOpen = std::function<bool(std::uint64_t id, const HttpRequest&)>;

  /// Listens on `bind`:`port` (0: any free port). Throws InputError with one clear line when
  /// the address is bad or the port cannot be bound ("cannot listen on 127.0.0.1:8765: Address
  /// already in use").
  HttpServer(boost::asio::io_context& io, const std::string& bind, std::uint16_t port, Handler handler,
             std::string stream_path, StreamOpen on_stream, ServerLimits limits = {});
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  std::uint16_t port() const;
  const std::string& address() const { return address_; }
  /// Queues one server-sent event (`data` is one line of JSON) for stream client `id`;
  /// `close_after`: end that stream once it is written. False if the client is gone.
  bool push(std::uint64_t id, const std::string& data, bool close_after = false);
  /// The ids of the open stream clients.
  std::vector<std::uint64_t> streams() const;
  /// Stream clients dropped for not keeping up, since the start.
  std::size_t dropped_slow() const;
  /// Stops accepting and closes every connection.
  void close();

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
  std::string address_;
};

}  // namespace rdv::view
