# rdv/uav_state: UAV -> planner, UGV at each decision point and on every phase change.
# Field for field the wire form of rdv::msg::UavState in idl/rdv_msgs.idl (docs/interop.md).
# No keys: filter on team_id and vehicle_id. Units: metres, seconds, joules.

# phase: the IDL enum UavPhase (32 bits on the wire, as int32)
int32 UAV_AT_TASK_NODE=0
int32 UAV_FLYING=1
int32 UAV_FLYING_TO_RENDEZVOUS=2
int32 UAV_LANDED_WAITING=3
int32 UAV_CHARGING=4
int32 UAV_COMPLETED=5
int32 UAV_DEPLETED=6

string team_id
string vehicle_id
float64 sim_time_s
uint64 seq
uint32 k                # tour index: the task node the UAV is at / heading to
float64 energy_j
float64 x
float64 y
int32 phase             # UAV_*
uint64 request_id       # non-zero at a decision point; echoed by UavCommand
