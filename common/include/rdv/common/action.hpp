#pragma once

// The UAV's four actions at a tour node, in this order everywhere: the CMDP's columns, the
// policy file's probabilities, the UavCommand message's action field, the mission log's
// "action" text (docs/solver.md, docs/mission_log.md). The one definition the solver, the
// mission core, the UAV executor and the processes share.

#include <cstdint>
#include <optional>
#include <string_view>

namespace rdv::common {

enum class Action : std::uint8_t { kForwardBe = 0, kForwardBr = 1, kRendezvousBe = 2, kRendezvousBr = 3 };
inline constexpr int kNumActions = 4;

/// "forward_be", "forward_br", "rendezvous_be", "rendezvous_br"; "unknown" for a value outside the enum.
const char* to_string(Action a);
/// The action of index `i` (0..kNumActions-1, the order above); nullopt outside it.
std::optional<Action> action_from_index(long long i);
/// The action named `name` (to_string's names); nullopt for any other text.
std::optional<Action> action_from_name(std::string_view name);

inline bool is_rendezvous(Action a) { return a == Action::kRendezvousBe || a == Action::kRendezvousBr; }
inline bool is_best_range(Action a) { return a == Action::kForwardBr || a == Action::kRendezvousBr; }

}  // namespace rdv::common
