#pragma once

// Message <-> domain conversion for the rdv_ugv_agent process. From-message functions
// validate and throw rdv::InputError naming the bad field.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "rdv/common/world.hpp"
#include "rdv/ugv/ugv_executor.hpp"
#include "rdv_msgs.h"

namespace rdv::ugv_node {

struct Ids {
  std::string team_id;
  std::string ugv_id;
  std::string uav_id;  ///< the UAV this UGV serves (decision points and commands are its)
};

msg::UgvState to_msg(const ugv::StateAnswer& a, const common::World& w, const Ids& ids, std::uint64_t seq);
msg::RendezvousStatus to_msg(const ugv::StatusReport& s, const Ids& ids, std::uint64_t seq);

/// RendezvousPlan -> Plan: node ids resolved, the path a connected road path ending at the
/// node, times finite. Throws InputError otherwise.
ugv::Plan to_plan(const msg::RendezvousPlan& m, const common::World& w);

/// A plan in the vehicle checkpoint, and back.
nlohmann::json checkpoint_json(const ugv::Plan& p);
ugv::Plan plan_from_checkpoint(const nlohmann::json& j, const common::World& w);
/// Whether a UavCommand's action is a rendezvous (throws InputError on an unknown action).
bool is_rendezvous_command(const msg::UavCommand& m);

}  // namespace rdv::ugv_node
