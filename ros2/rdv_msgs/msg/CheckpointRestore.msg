# rdv/checkpoint_restore: planner -> a vehicle that joined without its checkpoint.
# Field for field the wire form of rdv::msg::CheckpointRestore in idl/rdv_msgs.idl (docs/interop.md).
# No keys: filter on team_id and vehicle_id.

string team_id
string vehicle_id       # the vehicle answered
uint64 seq
uint64 request_id       # the request answered (the "joined" MissionEvent's request_id)
bool found              # false: no copy, a fresh start
string record_json      # found: the copy (JSON)
