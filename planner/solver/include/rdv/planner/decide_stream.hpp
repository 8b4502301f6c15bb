#pragma once

#include <string>
#include <string_view>

#include "rdv/planner/decision.hpp"

namespace rdv::planner {

/// One line of `rdv_plan decide` (docs/input_validation.md): a JSON situation in, one JSON
/// line out: the decision, or {"error": "line N: ..."} naming the problem. Every line is parsed
/// and checked on its own, so a bad line never ends the stream: no input bytes (invalid UTF-8,
/// numbers beyond double such as 1e400, integers beyond int) make it throw; only running out of
/// memory does. Returns an empty string for a blank line (no answer).
std::string decide_line(const DecisionService& service, const Policy& policy, std::string_view line, long line_no);

}  // namespace rdv::planner
