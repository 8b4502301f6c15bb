# rdv/mission_announcement: planner -> all; reliable + transient-local (latched), so late
# joiners catch up. The rdv processes publish it with --ros2 as DDS topic
# rt/rdv/mission_announcement (ROS topic /rdv/mission_announcement); docs/interop.md.
# Field for field the wire form of rdv::msg::MissionAnnouncement in idl/rdv_msgs.idl.
# ROS 2 messages have no keys: filter on team_id (the native type's key) yourself.

# state: the IDL enum MissionState (32 bits on the wire, as int32)
int32 MISSION_ANNOUNCED=0
int32 MISSION_RUNNING=1
int32 MISSION_FINISHED=2
int32 MISSION_ABORTED=3

string team_id
float64 sim_time_s
uint64 seq
string scenario_name
string scenario_hash
float64 delta           # risk bound: P(UAV runs out of energy) <= delta
uint64 seed
float64 time_scale      # 0 = event-driven, x = x times real time
uint32 tour_length_k    # number of UAV tour legs K
string uav_id
string ugv_id
string planner_id
int32 state             # MISSION_*
uint64 mission_id       # chosen at the planner's first run, kept across its restarts
uint32 incarnation      # 1 for the planner's first run, +1 per restart (order by incarnation, seq)
# A fleet (docs/distributed.md, "Fleets"): every UAV in the scenario's order, the UGV each is
# bound to and its tour length (uav_id, ugv_id empty and tour_length_k 0); empty for a single pair.
string[] fleet_uav_ids
string[] fleet_ugv_ids
uint32[] fleet_tour_lengths
