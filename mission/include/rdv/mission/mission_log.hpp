#pragma once

// The mission log's schema (docs/mission_log.md): every record kind, its fields, their JSON and
// their validation, in one place. The planner process writes the records (mission_log.jsonl, and
// each one published as a MissionEvent of kind kMissionEventKind), the mission core builds the
// ones the in-process simulator shares with it (decisions, decision points, rendezvous statuses,
// replans, outcome), and rdv_view reads them back, live or replayed. A record is one JSON object
// with a "kind"; the planner adds "wall_s" (seconds since its start) when it writes the line.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "rdv/common/error.hpp"
#include "rdv/common/world.hpp"
#include "rdv/planner/trial.hpp"

namespace rdv::mission::mission_log {

/// MissionEvent.kind of the planner's mission-log records on rdv/mission_event: json_payload is
/// one record of mission_log.jsonl, exactly as written there.
inline constexpr const char* kMissionEventKind = "log";

/// The JSON type a field must have.
enum class FieldType {
  kNumber,        ///< a finite number
  kIndex,         ///< a non-negative integer
  kInteger,       ///< any integer
  kString,
  kBool,
  kObject,
  kArray,
  kNumberOrNull,  ///< a finite number or null
  kObjectOrNull,  ///< an object or null
  kEdge,           ///< [from, to]: two road node ids
  kProbabilities,  ///< one non-negative number per action (rdv/common/action.hpp)
  kAny,
};
const char* to_string(FieldType t);

struct FieldSpec {
  const char* name;
  FieldType type;
  bool required;        ///< checked present by check_record; an optional field is checked when present
  const char* meaning;  ///< one line for docs/mission_log.md
};

/// One record kind: its name, who writes it, what it means, its fields.
struct KindSpec {
  const char* kind;
  const char* writer;  ///< "planner process", "mission core" (planner process and simulator), "rdv_view"
  const char* meaning;
  std::vector<FieldSpec> fields;
};

/// Every record kind, in the order docs/mission_log.md lists them.
const std::vector<KindSpec>& kinds();
/// The kind named `kind`; nullptr for a kind this build does not know.
const KindSpec* find_kind(std::string_view kind);

/// A mission-log record that breaks the schema: not JSON, not an object, a missing or ill-typed
/// field. The message names the record and the field, e.g.
/// `mission record 7 (decision): "probabilities": expected 4 non-negative numbers`.
class RecordError : public InputError {
 public:
  using InputError::InputError;
};

/// The error for record `record` at `where`: "<where> (<kind>): <what>".
RecordError record_error(const std::string& where, const nlohmann::json& record, const std::string& what);

/// Checks one record against its kind's fields (kinds()) and, for a decision, its action, its
/// probabilities and its rendezvous. A kind this build does not know passes with only its
/// "kind" checked (a newer planner's record). `where` names the record in errors ("line 7").
void check_record(const nlohmann::json& record, const std::string& where);
/// Parses one line of mission_log.jsonl (or one published record) and checks it.
nlohmann::json parse_record(const std::string& text, const std::string& where);

// ---- Builders of the records written in more than one place.

/// A UGV road state: "edge" [from, to] ids, "offset_m", "heading_task", "x", "y".
nlohmann::json ugv_position(const common::UgvState& s, const common::World& world);
/// A decision of the solver at tour node e.k (the decision records of the mission log, the
/// events of `rdv_plan simulate --json`; without "kind").
nlohmann::json decision_event(const planner::DecisionEvent& e, const common::World& world);
/// "uav_state": a UAV phase change.
nlohmann::json uav_state(double t_s, std::uint64_t k, double energy_j, double x, double y, const std::string& phase);
/// "ugv_state": the UGV's state as it reported it (edge by node ids).
nlohmann::json ugv_state(double t_s, const std::string& edge_from, const std::string& edge_to, double offset_m,
                         std::uint64_t heading_task, const std::string& phase);
/// "rendezvous_status": a vehicle's status of plan `plan_id`.
nlohmann::json rendezvous_status(const std::string& vehicle, double t_s, std::uint64_t plan_id,
                                 const std::string& status);
/// "rejected": a message the planner did not act on, and why.
nlohmann::json rejected(const std::string& message, const std::string& reason);
/// "vehicle_event": any other event a vehicle published (its kind `event`).
nlohmann::json vehicle_event(const std::string& source, const std::string& event, double t_s, const std::string& text);

}  // namespace rdv::mission::mission_log
