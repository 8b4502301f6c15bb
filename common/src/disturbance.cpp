#include "rdv/common/disturbance.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>
#include <utility>

#include "rdv/common/error.hpp"
#include "rdv/common/scenario.hpp"

namespace rdv::common {

namespace {

/// The shortest text that reads back as the same double.
std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string::size_type begin = 0;
  for (;;) {
    const auto end = s.find(sep, begin);
    out.push_back(s.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return out;
    begin = end + 1;
  }
}

struct SpecError {
  const std::string& spec;
  [[noreturn]] void operator()(const std::string& why) const {
    throw InputError("disturbance \"" + spec + "\": " + why);
  }
};

double number_field(const SpecError& fail, const std::string& text, const std::string& field) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) fail(field + " must be a number, got \"" + text + "\"");
  if (!std::isfinite(v)) fail(field + " must be a finite number, got " + text);
  return v;
}

int index_field(const SpecError& fail, const std::string& text, const std::string& field) {
  long long v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end || v < 0 || v > 1000000)
    fail(field + " must be an integer in [0, 1000000], got \"" + text + "\"");
  return static_cast<int>(v);
}

/// extra_task:K:X:Y or new_task:K:X:Y.
std::string task_spec(const ExtraTask& e) {
  return std::string(e.announced ? "new_task:" : "extra_task:") + std::to_string(e.after_k) + ":" + number_text(e.xy.x) +
         ":" + number_text(e.xy.y);
}

}  // namespace

Disturbances Disturbances::ugv_part() const {
  Disturbances d;
  d.ugv_stops = ugv_stops;
  d.ugv_speed_factor = ugv_speed_factor;
  return d;
}

Disturbances Disturbances::uav_part() const {
  Disturbances d;
  d.extra_tasks = extra_tasks;
  d.uav_energy_bias = uav_energy_bias;
  d.uav_energy_bias_from = uav_energy_bias_from;
  return d;
}

Disturbances Disturbances::planner_part() const {
  Disturbances d;
  for (const auto& e : extra_tasks)
    if (e.announced) d.extra_tasks.push_back(e);
  return d;
}

std::vector<std::string> Disturbances::specs() const {
  std::vector<std::string> out;
  for (const auto& s : ugv_stops) out.push_back("ugv_stop:" + number_text(s.at_s) + ":" + number_text(s.duration_s));
  if (ugv_speed_factor != 1.0) out.push_back("ugv_speed:" + number_text(ugv_speed_factor));
  for (const auto& e : extra_tasks) out.push_back(task_spec(e));
  if (uav_energy_bias != 1.0) out.push_back("uav_energy_bias:" + number_text(uav_energy_bias));
  if (uav_energy_bias_from)
    out.push_back("uav_energy_bias_from:" + std::to_string(uav_energy_bias_from->from_k) + ":" +
                  number_text(uav_energy_bias_from->factor));
  return out;
}

double Disturbances::ugv_drive_s(double a_s, double b_s) const {
  if (!affects_ugv()) return b_s - a_s;
  if (!(b_s > a_s)) return 0.0;
  // The time in [a, b] covered by the stops (their union: stops may overlap).
  std::vector<std::pair<double, double>> cut;
  for (const auto& s : ugv_stops) {
    const double lo = std::max(a_s, s.at_s);
    const double hi = std::min(b_s, s.at_s + s.duration_s);
    if (hi > lo) cut.emplace_back(lo, hi);
  }
  std::sort(cut.begin(), cut.end());
  double stopped = 0.0;
  double reach = a_s;
  for (const auto& [lo, hi] : cut) {
    const double from = std::max(lo, reach);
    if (hi > from) stopped += hi - from;
    reach = std::max(reach, hi);
  }
  return ugv_speed_factor * std::max(0.0, (b_s - a_s) - stopped);
}

const ExtraTask* Disturbances::extra_task_after(int k) const {
  for (const auto& e : extra_tasks)
    if (e.after_k == k) return &e;
  return nullptr;
}

const ExtraTask* Disturbances::announced_task_after(int k) const {
  const ExtraTask* e = extra_task_after(k);
  return e && e->announced ? e : nullptr;
}

void add_disturbance(Disturbances& d, const std::string& spec) {
  const SpecError fail{spec};
  const auto f = split(spec, ':');
  const std::string& kind = f[0];
  auto arity = [&](std::size_t n, const char* form) {
    if (f.size() != n + 1) fail(std::string("expected ") + form + " (" + std::to_string(n) + " field" + (n == 1 ? "" : "s") +
                                " after \"" + kind + ":\"), got " + std::to_string(f.size() - 1));
  };
  if (kind == "ugv_stop") {
    arity(2, "ugv_stop:T:N");
    const double t = number_field(fail, f[1], "T (stop start, sim time [s])");
    const double n = number_field(fail, f[2], "N (stop duration [s])");
    if (t < 0.0) fail("T (stop start, sim time [s]) must be >= 0, got " + f[1]);
    if (!(n > 0.0)) fail("N (stop duration [s]) must be > 0, got " + f[2]);
    d.ugv_stops.push_back({t, n});
  } else if (kind == "ugv_speed") {
    arity(1, "ugv_speed:F");
    const double v = number_field(fail, f[1], "F (speed factor)");
    if (!(v > 0.0 && v <= 1.0)) fail("F (speed factor) must be in (0, 1], got " + f[1]);
    if (std::exchange(d.ugv_speed_given, true)) fail("ugv_speed is given twice");
    d.ugv_speed_factor = v;
  } else if (kind == "extra_task" || kind == "new_task") {
    const bool announced = kind == "new_task";
    arity(3, announced ? "new_task:K:X:Y" : "extra_task:K:X:Y");
    const int k = index_field(fail, f[1], "K (tour node the UAV leaves)");
    const double x = number_field(fail, f[2], "X [m]");
    const double y = number_field(fail, f[3], "Y [m]");
    if (d.extra_task_after(k)) fail("tour node " + f[1] + " already has an extra task point");
    d.extra_tasks.push_back({k, {x, y}, announced});
  } else if (kind == "uav_energy_bias") {
    arity(1, "uav_energy_bias:F");
    const double v = number_field(fail, f[1], "F (energy factor)");
    if (!(v > 0.0 && v <= 10.0)) fail("F (energy factor) must be in (0, 10], got " + f[1]);
    if (std::exchange(d.uav_energy_bias_given, true)) fail("uav_energy_bias is given twice");
    d.uav_energy_bias = v;
  } else if (kind == "uav_energy_bias_from") {
    arity(2, "uav_energy_bias_from:K:F");
    const int k = index_field(fail, f[1], "K (tour node the bias starts at)");
    const double v = number_field(fail, f[2], "F (energy factor)");
    if (!(v > 0.0 && v <= 10.0)) fail("F (energy factor) must be in (0, 10], got " + f[2]);
    if (d.uav_energy_bias_from) fail("uav_energy_bias_from is given twice");
    d.uav_energy_bias_from = EnergyBiasFrom{k, v};
  } else {
    fail("unknown kind \"" + kind +
         "\" (ugv_stop:T:N, ugv_speed:F, extra_task:K:X:Y, new_task:K:X:Y, uav_energy_bias:F or uav_energy_bias_from:K:F)");
  }
}

Disturbances parse_disturbances(const std::vector<std::string>& specs) {
  Disturbances d;
  for (const auto& s : specs) add_disturbance(d, s);
  return d;
}

void check_disturbances(const Disturbances& d, const Scenario& s) {
  if (d.uav_energy_bias_from && d.uav_energy_bias_from->from_k >= s.legs())
    throw InputError("disturbance \"" + d.specs().back() + "\": K (tour node the bias starts at) must be in [0, " +
                     std::to_string(s.legs() - 1) + "] for scenario \"" + s.name + "\", got " +
                     std::to_string(d.uav_energy_bias_from->from_k));
  for (const auto& e : d.extra_tasks)
    if (e.after_k >= s.legs())
      throw InputError("disturbance \"" + task_spec(e) + "\": K (tour node the UAV leaves) must be in [0, " +
                       std::to_string(s.legs() - 1) + "] for scenario \"" + s.name + "\", got " +
                       std::to_string(e.after_k));
}

Disturbances disturbances_from_json(const nlohmann::json& j) {
  if (!j.is_array()) throw InputError("disturbances: expected an array of specs");
  std::vector<std::string> specs;
  for (const auto& e : j) {
    if (!e.is_string()) throw InputError("disturbances: every entry must be a spec string");
    specs.push_back(e.get<std::string>());
  }
  return parse_disturbances(specs);
}

std::string specs_text(const std::vector<std::string>& specs) {
  std::string out;
  for (const auto& spec : specs) out += (out.empty() ? "" : ", ") + spec;
  return out.empty() ? "none" : out;
}

}  // namespace rdv::common
