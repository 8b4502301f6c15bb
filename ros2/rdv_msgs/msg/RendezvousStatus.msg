# rdv/rendezvous_status: UAV, UGV -> planner.
# Field for field the wire form of rdv::msg::RendezvousStatus in idl/rdv_msgs.idl
# (docs/interop.md). No keys: filter on team_id and vehicle_id.

# status: the IDL enum RendezvousStatusKind (32 bits on the wire, as int32)
int32 RDV_ARRIVED=0
int32 RDV_CHARGING=1
int32 RDV_DONE=2
int32 RDV_ABORTED=3

string team_id
string vehicle_id       # which vehicle reports
float64 sim_time_s      # sim time of the status change
uint64 seq
uint64 plan_id          # the RendezvousPlan.plan_id this refers to
int32 status            # RDV_*
