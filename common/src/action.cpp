#include "rdv/common/action.hpp"

namespace rdv::common {

const char* to_string(Action a) {
  switch (a) {
    case Action::kForwardBe: return "forward_be";
    case Action::kForwardBr: return "forward_br";
    case Action::kRendezvousBe: return "rendezvous_be";
    case Action::kRendezvousBr: return "rendezvous_br";
  }
  return "unknown";
}

std::optional<Action> action_from_index(long long i) {
  if (i < 0 || i >= kNumActions) return std::nullopt;
  return static_cast<Action>(i);
}

std::optional<Action> action_from_name(std::string_view name) {
  for (int i = 0; i < kNumActions; ++i)
    if (name == to_string(static_cast<Action>(i))) return static_cast<Action>(i);
  return std::nullopt;
}

}  // namespace rdv::common
