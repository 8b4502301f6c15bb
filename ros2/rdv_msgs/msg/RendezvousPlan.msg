# rdv/rendezvous_plan: planner -> UGV; reliable + transient-local (latched). Each planner writes
# the plans of its one UGV, so its writer's latest sample is that UGV's current plan.
# Field for field the wire form of rdv::msg::RendezvousPlan in idl/rdv_msgs.idl
# (docs/interop.md). No keys: filter on team_id and ugv_id.

string team_id
string ugv_id
float64 sim_time_s
uint64 seq
uint64 plan_id          # unique per mission; echoed by RendezvousStatus
string uav_id
uint32 k                # UAV tour index at which the rendezvous starts
string node_id          # rendezvous road node
float64 x
float64 y
float64 meet_time_s     # sim time both vehicles should be at node_id
float64 recharge_s
string[] detour_path    # UGV's road node ids from its start to node_id
string ugv_start_edge_from
string ugv_start_edge_to
float64 ugv_start_offset_m
float64 ugv_start_x
float64 ugv_start_y
