# rdv/ugv_state: UGV -> planner, once per UAV decision point.
# Field for field the wire form of rdv::msg::UgvState in idl/rdv_msgs.idl (docs/interop.md).
# No keys: filter on team_id and vehicle_id.

# phase: the IDL enum UgvPhase (32 bits on the wire, as int32)
int32 UGV_PATROLLING=0
int32 UGV_DETOURING=1
int32 UGV_WAITING=2
int32 UGV_CHARGING=3
int32 UGV_RETURNING=4

string team_id
string vehicle_id
float64 sim_time_s
uint64 seq
string edge_from        # road node id the UGV left
string edge_to          # road node id the UGV is driving to
float64 offset_m        # distance travelled along edge_from -> edge_to
uint32 heading_task     # index into the UGV's task nodes it patrols towards
float64 x
float64 y
int32 phase             # UGV_*
string uav_id           # the UAV whose decision point this answers; empty: not an answer
uint64 request_id       # that decision point's request id; 0: not an answer
