#include "rdv/dds/topics.hpp"

#include <string>

namespace rdv::dds {

std::string wire_topic_name(std::string_view topic, Naming naming) {
  if (naming == Naming::kRos2) return std::string(kRos2TopicPrefix) + std::string(topic);
  return std::string(topic);
}

std::string wire_type_name(std::string_view type_name, Naming naming) {
  if (naming == Naming::kRos2) return std::string(kRos2TypeScope) + std::string(type_name) + "_";
  return std::string(kNativeTypeScope) + std::string(type_name);
}

const char* to_string(msg::UavPhase p) {
  switch (p) {
    case msg::UAV_AT_TASK_NODE: return "at_task_node";
    case msg::UAV_FLYING: return "flying";
    case msg::UAV_FLYING_TO_RENDEZVOUS: return "flying_to_rendezvous";
    case msg::UAV_LANDED_WAITING: return "landed_waiting";
    case msg::UAV_CHARGING: return "charging";
    case msg::UAV_COMPLETED: return "completed";
    case msg::UAV_DEPLETED: return "depleted";
  }
  return "unknown";
}

const char* to_string(msg::RendezvousStatusKind s) {
  switch (s) {
    case msg::RDV_ARRIVED: return "arrived";
    case msg::RDV_CHARGING: return "charging";
    case msg::RDV_DONE: return "done";
    case msg::RDV_ABORTED: return "aborted";
  }
  return "unknown";
}

const char* to_string(msg::UgvPhase p) {
  switch (p) {
    case msg::UGV_PATROLLING: return "patrolling";
    case msg::UGV_DETOURING: return "detouring";
    case msg::UGV_WAITING: return "waiting";
    case msg::UGV_CHARGING: return "charging";
    case msg::UGV_RETURNING: return "returning";
  }
  return "unknown";
}

}  // namespace rdv::dds
