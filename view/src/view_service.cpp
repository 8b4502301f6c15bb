#include "rdv/view/view_service.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string_view>
#include <utility>

#include <boost/asio/post.hpp>

#include "rdv_view_assets.hpp"

namespace rdv::view {

using nlohmann::json;
namespace asio = boost::asio;

namespace {

HttpReply json_reply(const json& j) { return {200, "application/json", j.dump() + "\n"}; }
HttpReply bad_request(const std::string& why) { return {400, "text/plain; charset=utf-8", why + "\n"}; }

/// A finite number from a query parameter, or nullopt when it is not one.
std::optional<double> number(const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

json xy(const Pose& p) { return {{"x", p.xy.x}, {"y", p.xy.y}}; }

}  // namespace

ViewService::ViewService(asio::io_context& io, const MissionView& model, ServiceOptions options,
                         std::function<double()> wall_s)
    : io_(io), model_(model), options_(std::move(options)), wall_s_(std::move(wall_s)), timer_(io) {
  server_ = std::make_unique<HttpServer>(
      io_, options_.bind, options_.port, [this](const HttpRequest& r) { return handle(r); }, "/api/stream",
      [this](std::uint64_t id, const HttpRequest& r) {
        std::size_t since = 0;  // the records the client has already
        if (const auto p = r.param("since"); p && number(*p) && *number(*p) >= 0) since = static_cast<std::size_t>(*number(*p));
        clients_[id] = {since, r.param("once").value_or("0") == "1"};
        asio::post(io_, [this, id, alive = std::weak_ptr<int>(alive_)] {
          if (!alive.expired()) send(id);  // the first message at once
        });
        return true;
      },
      options_.limits);
  schedule();
}

ViewService::~ViewService() { close(); }

std::string ViewService::url() const { return "http://" + server_->address() + ":" + std::to_string(port()) + "/"; }

void ViewService::close() {
  if (closed_) return;
  closed_ = true;
  timer_.cancel();
  server_->close();
}

double ViewService::now_s() const {
  if (live()) return model_.live_sim_time(wall_s_());
  return model_.end_time().value_or(model_.latest_sim_time());
}

json ViewService::tick_message(std::size_t& cursor) const {
  const double t = now_s();
  const bool is_live = live();
  // Where the vehicles will be one tick later at the mission's pace: the page moves the
  // markers from `state` toward `ahead` during the tick (docs/view.md, "Smooth motion").
  double t2 = t;
  if (is_live && model_.time_scale() > 0.0) t2 = t + options_.tick_s * model_.time_scale();
  if (const auto end = model_.end_time()) t2 = std::min(t2, *end);
  json m = {{"live", is_live},
            {"replay", !options_.live},
            {"tick_s", options_.tick_s},
            {"state", model_.state(t)},
            {"ahead",
             {{"t_s", t2}, {"uav", xy(model_.uav_at(t2))}, {"ugv", xy(model_.ugv_at(t2))}, {"pending", model_.pending_at(t2)}}}};
  const std::size_t n = model_.record_count();
  const std::size_t upto = std::min(n, cursor + options_.max_records_per_message);
  json recs = model_.records(cursor);
  if (recs.size() > upto - cursor) recs.erase(recs.begin() + static_cast<std::ptrdiff_t>(upto - cursor), recs.end());
  m["records"] = std::move(recs);
  m["records_total"] = n;
  cursor = upto;
  return m;
}

void ViewService::send(std::uint64_t id) {
  auto it = clients_.find(id);
  if (it == clients_.end()) return;
  const bool ok = server_->push(id, tick_message(it->second.cursor).dump(), it->second.once);
  if (!ok || it->second.once) clients_.erase(it);
}

void ViewService::schedule() {
  if (closed_) return;
  timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.tick_s)));
  timer_.async_wait([this, alive = std::weak_ptr<int>(alive_)](const boost::system::error_code& ec) {
    if (ec || alive.expired() || closed_) return;
    // Clients the server closed (gone, too slow) are forgotten.
    const auto open = server_->streams();
    for (auto it = clients_.begin(); it != clients_.end();)
      it = std::find(open.begin(), open.end(), it->first) == open.end() ? clients_.erase(it) : std::next(it);
    std::vector<std::uint64_t> ids;
    for (const auto& [id, c] : clients_) ids.push_back(id);
    for (auto id : ids) send(id);
    schedule();
  });
}

std::optional<HttpReply> ViewService::handle(const HttpRequest& r) const {
  const std::string path = r.path == "/" ? "/index.html" : r.path;
  for (const auto& a : assets::kAll)
    if (a.path == path)
      return HttpReply{200, std::string(a.content_type), std::string(reinterpret_cast<const char*>(a.data), a.size)};
  if (path == "/api/scene") return json_reply(model_.scene());
  if (path == "/api/state") {
    double t = now_s();
    if (const auto p = r.param("t")) {
      const auto v = number(*p);
      if (!v) return bad_request("t: expected a finite sim time in seconds, got \"" + *p + "\"");
      t = *v;
    }
    json s = model_.state(t);
    s["live"] = live();
    s["replay"] = !options_.live;
    s["now_s"] = now_s();
    return json_reply(s);
  }
  if (path == "/api/log") {
    std::size_t since = 0;
    if (const auto p = r.param("since")) {
      const auto v = number(*p);
      if (!v || *v < 0 || *v != std::floor(*v)) return bad_request("since: expected a record index, got \"" + *p + "\"");
      since = static_cast<std::size_t>(*v);
    }
    return json_reply(model_.records(since));
  }
  return std::nullopt;
}

}  // namespace rdv::view
