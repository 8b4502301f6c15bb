/* A foreign DDS participant for the interop and security tests: Eclipse Cyclone DDS (C API).
 * Built twice from this one source (cyclone_types.h): cyclone_client with the types idlc makes of
 * the project's idl/rdv_msgs.idl (native naming), cyclone_client_ros2 with the types idlc makes
 * of the DDS IDL rosidl would generate from ros2/rdv_msgs/msg/<Msg>.msg (ROS 2 naming: topics
 * rt/rdv/..., keyless types rdv_msgs::msg::dds_::..._), i.e. what a ROS 2 node sees. It joins a
 * mission's domain, reads all eight topics for a while, prints every sample of the team as one
 * JSON line ("topic": the rdv name) and, at the end, per topic the DDS topic and type names, the
 * samples seen and the writers matched (all, and those of the team's participants, named
 * "<id>@<team>": other missions may share the domain). Optionally it acts as
 * a foreign UAV bridge: once the announcement says the mission runs, it sends one
 * RendezvousRequest for tour node K. It stops after S seconds, or half a second after the
 * team's announcement says FINISHED or ABORTED.
 *
 *   cyclone_client --domain D --team T --seconds S [--request-k K --uav-id ID --lease L]
 *                  [--participant-name NAME]
 *
 * The rdv processes obey a team member only by its participant name ("uav1@team1", see
 * docs/security.md): a bridge for the team's UAV names its participant so; without a name (or
 * with another) its requests are rejected and logged.
 * Cyclone must be told to use loopback and unicast peers (docs/interop.md); the tests pass that
 * configuration in CYCLONEDDS_URI.
 * Exit: 0 ran, 1 a DDS call failed, 2 bad arguments. */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cyclone_types.h"

enum { kTopics = 8, kMaxSamples = 16 };

/* Prints the sample if it is of `team`; returns whether it was. */
typedef int (*print_fn)(const void* sample, const char* team);

static void print_head(const char* topic, const char* team, double t, unsigned long long seq) {
  printf("{\"topic\":\"%s\",\"team\":\"%s\",\"sim_time_s\":%.17g,\"seq\":%llu", topic, team, t, seq);
}

static int p_announcement(const void* s, const char* team) {
  const RDV_T(MissionAnnouncement)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/mission_announcement", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"state\":%d,\"uav_id\":\"%s\",\"ugv_id\":\"%s\",\"planner_id\":\"%s\"}\n", (int)m->RDV_F(state), m->RDV_F(uav_id),
         m->RDV_F(ugv_id), m->RDV_F(planner_id));
  return 1;
}
static int p_uav_state(const void* s, const char* team) {
  const RDV_T(UavState)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/uav_state", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"vehicle_id\":\"%s\",\"k\":%u,\"energy_j\":%.17g,\"phase\":%d,\"request_id\":%llu}\n", m->RDV_F(vehicle_id),
         (unsigned)m->RDV_F(k), m->RDV_F(energy_j), (int)m->RDV_F(phase), (unsigned long long)m->RDV_F(request_id));
  return 1;
}
static int p_ugv_state(const void* s, const char* team) {
  const RDV_T(UgvState)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/ugv_state", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"vehicle_id\":\"%s\",\"edge\":[\"%s\",\"%s\"],\"offset_m\":%.17g}\n", m->RDV_F(vehicle_id), m->RDV_F(edge_from),
         m->RDV_F(edge_to), m->RDV_F(offset_m));
  return 1;
}
static int p_command(const void* s, const char* team) {
  const RDV_T(UavCommand)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/uav_command", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"k\":%u,\"action\":%d,\"rendezvous_node\":\"%s\",\"request_id\":%llu}\n", (unsigned)m->RDV_F(k), (int)m->RDV_F(action),
         m->RDV_F(rendezvous_node), (unsigned long long)m->RDV_F(request_id));
  return 1;
}
static int p_plan(const void* s, const char* team) {
  const RDV_T(RendezvousPlan)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/rendezvous_plan", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"plan_id\":%llu,\"k\":%u,\"node_id\":\"%s\"}\n", (unsigned long long)m->RDV_F(plan_id), (unsigned)m->RDV_F(k),
         m->RDV_F(node_id));
  return 1;
}
static int p_status(const void* s, const char* team) {
  const RDV_T(RendezvousStatus)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/rendezvous_status", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"vehicle_id\":\"%s\",\"plan_id\":%llu,\"status\":%d}\n", m->RDV_F(vehicle_id), (unsigned long long)m->RDV_F(plan_id),
         (int)m->RDV_F(status));
  return 1;
}
static int p_request(const void* s, const char* team) {
  const RDV_T(RendezvousRequest)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/rendezvous_request", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"vehicle_id\":\"%s\",\"k\":%u}\n", m->RDV_F(vehicle_id), (unsigned)m->RDV_F(k));
  return 1;
}
static int p_event(const void* s, const char* team) {
  const RDV_T(MissionEvent)* m = s;
  if (strcmp(m->RDV_F(team_id), team) != 0) return 0;
  print_head("rdv/mission_event", m->RDV_F(team_id), m->RDV_F(sim_time_s), (unsigned long long)m->RDV_F(seq));
  printf(",\"source_id\":\"%s\",\"kind\":\"%s\",\"k\":%u}\n", m->RDV_F(source_id), m->RDV_F(kind), (unsigned)m->RDV_F(k));
  return 1;
}

struct TopicSpec {
  const char* name;     /* the rdv topic */
  const char* dds_name; /* the DDS topic in this naming mode */
  const dds_topic_descriptor_t* desc;
  int latched; /* the writers are transient-local: read their history too */
  print_fn print;
};

static const struct TopicSpec kSpecs[kTopics] = {
    {"rdv/mission_announcement", RDV_TOPIC_PREFIX "rdv/mission_announcement", &RDV_DESC(MissionAnnouncement), 1, p_announcement},
    {"rdv/uav_state", RDV_TOPIC_PREFIX "rdv/uav_state", &RDV_DESC(UavState), 0, p_uav_state},
    {"rdv/ugv_state", RDV_TOPIC_PREFIX "rdv/ugv_state", &RDV_DESC(UgvState), 0, p_ugv_state},
    {"rdv/uav_command", RDV_TOPIC_PREFIX "rdv/uav_command", &RDV_DESC(UavCommand), 0, p_command},
    {"rdv/rendezvous_plan", RDV_TOPIC_PREFIX "rdv/rendezvous_plan", &RDV_DESC(RendezvousPlan), 1, p_plan},
    {"rdv/rendezvous_status", RDV_TOPIC_PREFIX "rdv/rendezvous_status", &RDV_DESC(RendezvousStatus), 0, p_status},
    {"rdv/rendezvous_request", RDV_TOPIC_PREFIX "rdv/rendezvous_request", &RDV_DESC(RendezvousRequest), 0, p_request},
    {"rdv/mission_event", RDV_TOPIC_PREFIX "rdv/mission_event", &RDV_DESC(MissionEvent), 0, p_event},
};

enum { kMaxWriters = 16, kMaxParticipants = 256 };

/* Whether the participant `key` (from the DCPSParticipant reader `participants`) is named as a
 * member of `team`: "<member id>@<team>", the names the rdv processes give their participants. */
static int member_of_team(dds_entity_t participants, const dds_guid_t* key, const char* team) {
  void* buf[kMaxParticipants] = {0};
  dds_sample_info_t si[kMaxParticipants];
  const dds_return_t n = dds_read(participants, buf, si, kMaxParticipants, kMaxParticipants);
  int member = 0;
  for (int i = 0; i < n; ++i) {
    const dds_builtintopic_participant_t* p = buf[i];
    char* name = NULL;
    if (!si[i].valid_data || memcmp(&p->key, key, sizeof *key) != 0) continue;
    if (dds_qget_entity_name(p->qos, &name) && name != NULL) {
      const char* at = strrchr(name, '@');
      member = at != NULL && strcmp(at + 1, team) == 0;
      dds_free(name);
    }
  }
  if (n > 0) dds_return_loan(participants, buf, n);
  return member;
}

/* The writers of one topic seen matched so far that belong to the team (by instance handle). */
struct TeamWriters {
  dds_instance_handle_t seen[kMaxWriters];
  int n;
};

/* Adds the reader's currently matched writers that belong to `team` to `w`. */
static void note_team_writers(dds_entity_t reader, dds_entity_t participants, const char* team, struct TeamWriters* w) {
  dds_instance_handle_t handles[kMaxWriters];
  const dds_return_t n = dds_get_matched_publications(reader, handles, kMaxWriters);
  for (int i = 0; i < n && i < kMaxWriters; ++i) {
    int known = 0;
    for (int j = 0; j < w->n; ++j) known |= w->seen[j] == handles[i];
    if (known || w->n == kMaxWriters) continue;
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, handles[i]);
    if (ep == NULL) continue;
    if (member_of_team(participants, &ep->participant_key, team)) w->seen[w->n++] = handles[i];
    dds_builtintopic_free_endpoint(ep);
  }
}

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_client: %s: %s\n", what, dds_strretcode(rc));
  return 1;
}

int main(int argc, char** argv) {
  long domain = -1;
  const char* team = NULL;
  double seconds = 5.0;
  long request_k = -1;
  const char* uav_id = "uav1";
  double lease = 1.0;
  const char* participant_name = NULL;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (strcmp(argv[i], "--domain") == 0) domain = strtol(argv[i + 1], NULL, 10);
    else if (strcmp(argv[i], "--team") == 0) team = argv[i + 1];
    else if (strcmp(argv[i], "--seconds") == 0) seconds = strtod(argv[i + 1], NULL);
    else if (strcmp(argv[i], "--request-k") == 0) request_k = strtol(argv[i + 1], NULL, 10);
    else if (strcmp(argv[i], "--uav-id") == 0) uav_id = argv[i + 1];
    else if (strcmp(argv[i], "--lease") == 0) lease = strtod(argv[i + 1], NULL);
    else if (strcmp(argv[i], "--participant-name") == 0) participant_name = argv[i + 1];
    else {
      fprintf(stderr, "cyclone_client: unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  if (domain < 0 || domain > 232 || team == NULL || !(seconds > 0.0 && seconds < 3600.0) || !(lease > 0.0)) {
    fprintf(stderr, "usage: cyclone_client --domain D --team T --seconds S [--request-k K --uav-id ID --lease L]\n");
    return 2;
  }

  dds_qos_t* pq = dds_create_qos();
  if (participant_name != NULL) dds_qset_entity_name(pq, participant_name);
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, pq, NULL);
  dds_delete_qos(pq);
  if (pp < 0) return fail("dds_create_participant", pp);
  dds_entity_t readers[kTopics];
  dds_entity_t topics[kTopics];
  long samples[kTopics] = {0};
  long team_samples[kTopics] = {0};
  struct TeamWriters team_writers[kTopics];
  uint32_t matched_seen[kTopics] = {0};
  memset(team_writers, 0, sizeof team_writers);
  const dds_entity_t participants = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL);
  if (participants < 0) return fail("DCPSParticipant reader", participants);
  for (int t = 0; t < kTopics; ++t) {
    topics[t] = dds_create_topic(pp, kSpecs[t].desc, kSpecs[t].dds_name, NULL, NULL);
    if (topics[t] < 0) return fail(kSpecs[t].dds_name, topics[t]);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_durability(q, kSpecs[t].latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT); /* count only the mission's writers */
    readers[t] = dds_create_reader(pp, topics[t], q, NULL);
    dds_delete_qos(q);
    if (readers[t] < 0) return fail("dds_create_reader", readers[t]);
  }

  /* The foreign bridge's writer: reliable, and a liveliness lease no longer than the one the
     planner's reader requests (Cyclone's default, infinite, would not match it). */
  dds_entity_t request_writer = 0;
  if (request_k >= 0) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, (dds_duration_t)(lease * 0.5 * 1e9));
    dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);
    request_writer = dds_create_writer(pp, topics[6], q, NULL);
    dds_delete_qos(q);
    if (request_writer < 0) return fail("dds_create_writer", request_writer);
  }
  int request_sent = 0;
  int running = 0;
  dds_time_t stop_at = 0; /* set when the mission is over */
  dds_time_t next_scan = 0;

  void* buf[kMaxSamples];
  dds_sample_info_t info[kMaxSamples];
  const dds_time_t end = dds_time() + (dds_time_t)(seconds * 1e9);
  while (dds_time() < end && (stop_at == 0 || dds_time() < stop_at)) {
    for (int t = 0; t < kTopics; ++t) {
      memset(buf, 0, sizeof buf);
      const dds_return_t n = dds_take(readers[t], buf, info, kMaxSamples, kMaxSamples);
      if (n < 0) return fail("dds_take", n);
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        ++samples[t];
        team_samples[t] += kSpecs[t].print(buf[i], team);
        if (t == 0) {
          const RDV_T(MissionAnnouncement)* a = buf[i];
          if (strcmp(a->RDV_F(team_id), team) == 0 && a->RDV_F(state) == RDV_C(MissionAnnouncement, MISSION_RUNNING)) running = 1;
          if (strcmp(a->RDV_F(team_id), team) == 0 && (a->RDV_F(state) == RDV_C(MissionAnnouncement, MISSION_FINISHED) || a->RDV_F(state) == RDV_C(MissionAnnouncement, MISSION_ABORTED)) &&
              stop_at == 0)
            stop_at = dds_time() + DDS_MSECS(500);
        }
      }
      if (n > 0) dds_return_loan(readers[t], buf, n);
      /* On every new match, and every 100 ms (a writer may match before its participant's
         name is readable). */
      dds_subscription_matched_status_t ms;
      if (dds_get_subscription_matched_status(readers[t], &ms) == 0 &&
          (ms.total_count != matched_seen[t] || dds_time() >= next_scan)) {
        matched_seen[t] = ms.total_count;
        note_team_writers(readers[t], participants, team, &team_writers[t]);
      }
    }
    if (request_writer > 0 && running && !request_sent) {
      dds_publication_matched_status_t st;
      if (dds_get_publication_matched_status(request_writer, &st) == 0 && st.current_count > 0) {
        RDV_T(RendezvousRequest) r;
        memset(&r, 0, sizeof r);
        r.RDV_F(team_id) = (char*)team;
        r.RDV_F(vehicle_id) = (char*)uav_id;
        r.RDV_F(seq) = 1;
        r.RDV_F(k) = (uint32_t)request_k;
        r.RDV_F(reason) = (char*)"foreign bridge (cyclone_client)";
        const dds_return_t rc = dds_write(request_writer, &r);
        if (rc < 0) return fail("dds_write", rc);
        request_sent = 1;
        printf("{\"sent\":\"rdv/rendezvous_request\",\"k\":%ld}\n", request_k);
      }
    }
    if (dds_time() >= next_scan) next_scan = dds_time() + DDS_MSECS(100);
    fflush(stdout);
    dds_sleepfor(DDS_MSECS(5));
  }

  printf("{\"summary\":{");
  for (int t = 0; t < kTopics; ++t) {
    dds_subscription_matched_status_t st;
    memset(&st, 0, sizeof st);
    dds_get_subscription_matched_status(readers[t], &st);
    printf("%s\"%s\":{\"dds_topic\":\"%s\",\"type\":\"%s\",\"keyed\":%s,\"samples\":%ld,\"team_samples\":%ld,"
           "\"matched_total\":%u,\"team_writers\":%d}",
           t ? "," : "", kSpecs[t].name, kSpecs[t].dds_name, kSpecs[t].desc->m_typename,
           kSpecs[t].desc->m_nkeys > 0 ? "true" : "false", samples[t], team_samples[t], (unsigned)st.total_count,
           team_writers[t].n);
  }
  printf("},\"naming\":\"%s\",\"request_sent\":%s}\n", RDV_NAMING, request_sent ? "true" : "false");
  dds_delete(pp);
  return 0;
}
