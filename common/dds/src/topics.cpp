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

}  // namespace rdv::dds
