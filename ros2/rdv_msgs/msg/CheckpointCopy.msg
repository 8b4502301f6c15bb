# rdv/checkpoint_copy: UAV / UGV -> planner, after each write of the vehicle's checkpoint.
# Field for field the wire form of rdv::msg::CheckpointCopy in idl/rdv_msgs.idl (docs/interop.md).
# No keys: filter on team_id and vehicle_id.

string team_id
string vehicle_id
uint64 seq
uint64 mission_id
string record_json      # the checkpoint record (JSON), as the vehicle saved it
