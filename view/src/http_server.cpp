#include "rdv/view/http_server.hpp"

#include <chrono>
#include <deque>
#include <map>
#include <utility>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "rdv/common/error.hpp"

namespace rdv::view {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string url_decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%' && i + 2 < s.size() && hex_value(s[i + 1]) >= 0 && hex_value(s[i + 2]) >= 0) {
      out += static_cast<char>(hex_value(s[i + 1]) * 16 + hex_value(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

std::optional<std::string> HttpRequest::param(const std::string& name) const {
  std::size_t pos = 0;
  while (pos <= query.size()) {
    const std::size_t amp = std::min(query.find('&', pos), query.size());
    const std::string item = query.substr(pos, amp - pos);
    const std::size_t eq = item.find('=');
    if (url_decode(item.substr(0, eq)) == name) return eq == std::string::npos ? std::string() : url_decode(item.substr(eq + 1));
    pos = amp + 1;
  }
  return std::nullopt;
}

class Session;

struct HttpServer::Impl : std::enable_shared_from_this<HttpServer::Impl> {
  Impl(asio::io_context& io, Handler h, std::string sp, StreamOpen so, ServerLimits l)
      : io(io), acceptor(io), handler(std::move(h)), stream_path(std::move(sp)), on_stream(std::move(so)), limits(l) {}
  void accept();
  void remove(std::uint64_t id) {
    sessions.erase(id);
    streams.erase(id);
  }

  asio::io_context& io;
  tcp::acceptor acceptor;
  Handler handler;
  std::string stream_path;
  StreamOpen on_stream;
  ServerLimits limits;
  std::map<std::uint64_t, std::shared_ptr<Session>> sessions;
  std::map<std::uint64_t, std::weak_ptr<Session>> streams;
  std::uint64_t next_id = 1;
  std::size_t dropped_slow = 0;
  bool closed = false;
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, std::weak_ptr<HttpServer::Impl> server, std::uint64_t id, const ServerLimits& limits)
      : stream_(std::move(socket)), server_(std::move(server)), id_(id), limits_(limits) {}

  void start() { read(); }

  /// Queues `text` for writing; false (and the client dropped) when the queue is full.
  bool enqueue(std::string text, bool close_after) {
    if (closed_) return false;
    if (queue_.size() >= limits_.max_queued || queued_bytes_ + text.size() > limits_.max_queued_bytes) {
      if (auto s = server_.lock()) ++s->dropped_slow;
      close();
      return false;
    }
    queued_bytes_ += text.size();
    queue_.push_back(std::make_shared<const std::string>(std::move(text)));
    close_after_ = close_after_ || close_after;
    if (!writing_) write_next();
    return true;
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
    if (auto s = server_.lock()) s->remove(id_);
  }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(0);
    stream_.expires_after(seconds(limits_.request_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) return close();
    auto server = server_.lock();
    if (!server) return close();
    const auto& req = parser_->get();
    const std::string target(req.target());
    const std::size_t q = target.find('?');
    HttpRequest r{target.substr(0, q), q == std::string::npos ? std::string() : target.substr(q + 1)};
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return answer({405, "text/plain", "only GET\n"}, false, req.version());
    if (r.path == server->stream_path && server->on_stream && server->on_stream(id_, r)) {
      server->streams[id_] = weak_from_this();
      streaming_ = true;
      stream_.expires_never();
      enqueue("HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\nConnection: close\r\n"
              "Access-Control-Allow-Origin: *\r\n\r\nretry: 200\n\n",
              false);
      watch_close();
      return;
    }
    std::optional<HttpReply> reply;
    try {
      reply = server->handler(r);
    } catch (const std::exception& e) {
      reply = HttpReply{400, "text/plain", std::string(e.what()) + "\n"};
    }
    if (!reply) reply = HttpReply{404, "text/plain", "not found: " + r.path + "\n"};
    answer(*reply, req.keep_alive(), req.version(), req.method() == http::verb::head);
  }

  void answer(const HttpReply& reply, bool keep_alive, unsigned version, bool head = false) {
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(reply.status), version);
    res->set(http::field::server, "rdv_view");
    res->set(http::field::content_type, reply.content_type);
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(keep_alive);
    if (!head) res->body() = reply.body;
    res->prepare_payload();
    stream_.expires_after(seconds(limits_.request_timeout_s));
    http::async_write(stream_, *res, [self = shared_from_this(), res, keep_alive](beast::error_code ec, std::size_t) {
      if (ec || !keep_alive) return self->close();
      self->read();
    });
  }

  /// A stream client sends nothing more; a read ending means it went away.
  void watch_close() {
    stream_.socket().async_read_some(asio::buffer(sink_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      self->watch_close();
    });
  }

  void write_next() {
    writing_ = true;
    auto msg = queue_.front();
    stream_.expires_after(seconds(limits_.request_timeout_s));  // a client that stops reading is dropped
    asio::async_write(stream_, asio::buffer(*msg), [self = shared_from_this(), msg](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (self->closed_) return;
      self->queued_bytes_ -= msg->size();
      self->queue_.pop_front();
      if (ec) return self->close();
      if (!self->queue_.empty()) return self->write_next();
      if (self->close_after_) return self->close();
      if (self->streaming_) self->stream_.expires_never();
    });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
  std::weak_ptr<HttpServer::Impl> server_;
  std::uint64_t id_;
  ServerLimits limits_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool streaming_ = false;
  bool close_after_ = false;
  bool closed_ = false;
  char sink_[512];
};

void HttpServer::Impl::accept() {
  acceptor.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
    if (self->closed) return;
    if (!ec) {
      if (self->sessions.size() >= self->limits.max_clients) {
        beast::error_code ignored;
        socket.close(ignored);
      } else {
        const std::uint64_t id = self->next_id++;
        auto s = std::make_shared<Session>(std::move(socket), self, id, self->limits);
        self->sessions[id] = s;
        s->start();
      }
    }
    self->accept();
  });
}

HttpServer::HttpServer(asio::io_context& io, const std::string& bind, std::uint16_t port, Handler handler,
                       std::string stream_path, StreamOpen on_stream, ServerLimits limits)
    : impl_(std::make_shared<Impl>(io, std::move(handler), std::move(stream_path), std::move(on_stream), limits)) {
  beast::error_code ec;
  const auto addr = asio::ip::make_address(bind, ec);
  if (ec) throw InputError("--bind " + bind + ": not an IP address");
  const tcp::endpoint ep(addr, port);
  const std::string where = (addr.is_v6() ? "[" + bind + "]" : bind) + ":" + std::to_string(port);
  impl_->acceptor.open(ep.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(ep, ec);
  if (!ec) impl_->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw InputError("cannot listen on " + where + ": " + ec.message());
  address_ = addr.is_v6() ? "[" + addr.to_string() + "]" : addr.to_string();
  impl_->accept();
}

HttpServer::~HttpServer() { close(); }

std::uint16_t HttpServer::port() const {
  beast::error_code ec;
  const auto ep = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

bool HttpServer::push(std::uint64_t id, const std::string& data, bool close_after) {
  const auto it = impl_->streams.find(id);
  if (it == impl_->streams.end()) return false;
  auto s = it->second.lock();
  return s && s->enqueue("data: " + data + "\n\n", close_after);
}

std::vector<std::uint64_t> HttpServer::streams() const {
  std::vector<std::uint64_t> ids;
  for (const auto& [id, s] : impl_->streams) ids.push_back(id);
  return ids;
}

std::size_t HttpServer::dropped_slow() const { return impl_->dropped_slow; }

void HttpServer::close() {
  if (impl_->closed) return;
  impl_->closed = true;
  beast::error_code ec;
  impl_->acceptor.close(ec);
  auto sessions = impl_->sessions;  // close() removes from the map
  for (auto& [id, s] : sessions) s->close();
}

}  // namespace rdv::view
