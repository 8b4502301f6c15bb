#include "rdv/planner/decide_stream.hpp"

#include <exception>
#include <new>

#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"

namespace rdv::planner {

using nlohmann::json;

std::string decide_line(const DecisionService& service, const Policy& policy, std::string_view line, long line_no) {
  if (line.find_first_not_of(" \t\r") == std::string_view::npos) return {};
  const std::string where = "line " + std::to_string(line_no) + ": ";
  json out;
  try {
    const json in = json::parse(line);
    out = to_json(service.decide(situation_from_json(in, *policy.world)), policy);
  } catch (const json::parse_error& e) {
    out = {{"error", where + "invalid JSON: " + e.what()}};
  } catch (const json::out_of_range& e) {  // e.g. 1e400: beyond a double
    out = {{"error", where + "number out of range: " + e.what()}};
  } catch (const json::exception& e) {
    out = {{"error", where + "invalid situation: " + e.what()}};
  } catch (const rdv::Error& e) {
    out = {{"error", where + e.what()}};
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    out = {{"error", where + "internal error: " + e.what()}};
  }
  // A parse error quotes the bytes it stopped at, which may not be UTF-8: replace them (U+FFFD)
  // rather than fail to print the answer.
  return out.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace rdv::planner
