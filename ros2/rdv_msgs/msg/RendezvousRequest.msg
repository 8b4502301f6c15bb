# rdv/rendezvous_request: UAV -> planner; the vehicle asks for a rendezvous on its own (e.g. the
# real battery is below what the model predicts). Honoured only from the team's UAV participant.
# Field for field the wire form of rdv::msg::RendezvousRequest in idl/rdv_msgs.idl
# (docs/interop.md). No keys.

string team_id
string vehicle_id
float64 sim_time_s
uint64 seq
uint32 k
float64 energy_j
string reason
