# rdv/uav_command: planner -> UAV (and UGV); answers one UavState decision point.
# Field for field the wire form of rdv::msg::UavCommand in idl/rdv_msgs.idl (docs/interop.md).
# No keys: filter on team_id and vehicle_id.

# action (already a 32-bit integer in the IDL; the CMDP's fixed action order)
int32 ACTION_FORWARD_BE=0
int32 ACTION_FORWARD_BR=1
int32 ACTION_RENDEZVOUS_BE=2
int32 ACTION_RENDEZVOUS_BR=3

string team_id
string vehicle_id
float64 sim_time_s
uint64 seq
uint64 request_id       # the UavState.request_id this answers
uint32 k
int32 action            # ACTION_*
string rendezvous_node  # road node id; empty for forward actions
float64 x
float64 y
float64 meet_time_s
bool off_model          # decision made outside the solved policy (fallback)
uint64 plan_id          # rendezvous: the RendezvousPlan.plan_id sent to the UGV; forward: 0
