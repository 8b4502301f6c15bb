# rdv/mission_event: any process -> log; keep-all history.
# Field for field the wire form of rdv::msg::MissionEvent in idl/rdv_msgs.idl (docs/interop.md).
# No keys: filter on team_id and source_id.

string team_id
string source_id        # process / vehicle that emitted the event
float64 sim_time_s
uint64 seq
string kind
string text
uint32 k
string json_payload
