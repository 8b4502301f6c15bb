#!/usr/bin/env bash
# DDS-Security 1.1 credentials for one team (docs/security.md), made with the openssl command:
#   identity_ca.pem / permissions_ca.pem    two CAs (ECDSA P-256, self-signed), keys beside them
#   ROLE.cert.pem ROLE.key.pem              one identity per role (planner, uav, ugv, view), signed by the identity CA
#   governance.xml governance.p7s           domain rules, S/MIME-signed by the permissions CA
#   ROLE.permissions.xml / .p7s             what each role may publish and subscribe, signed likewise
# A process given `--security DIR` uses DIR/identity_ca.pem, DIR/permissions_ca.pem,
# DIR/governance.p7s and its role's three files.
#
# Usage: make_credentials.sh --out DIR [--team T] [--days N] [--domains MIN-MAX]
#                            [--not-before YYYYMMDDHHMMSSZ] [--not-after YYYYMMDDHHMMSSZ]
#                            [--uavs "ID ..."] [--ugvs "ID ..."]
#   --team       part of every subject name (CN=rdv-ROLE-T,O=rdv); default "team1"
#   --days       validity of everything from now (default 30); --not-before/--not-after set the
#                identities' and permissions' validity explicitly instead (e.g. an expired set for tests)
#   --domains    DDS domain ids the governance and permissions cover (default 0-232)
#   --uavs "ID ...", --ugvs "ID ..."  a fleet's vehicles (docs/security.md, "Fleets"): one identity
#                more per vehicle, ID.cert.pem etc. (CN=rdv-ID-T), with its kind's permissions; a
#                vehicle authenticates as its id, so one cannot speak for another
# DIR must not exist or be empty; the files are written to DIR.tmp.* and moved into place at
# the end, so a failed run leaves nothing half-made. The CA keys stay in DIR: for throw-away
# mission credentials that is fine; for real vehicles keep the CA keys off the vehicles.
# Exit: 0 made, 1 an openssl step failed (its message is printed), 2 bad usage.
set -Eeuo pipefail

die_usage() { echo "make_credentials: $*" >&2; echo "usage: make_credentials.sh --out DIR [--team T] [--days N] [--domains MIN-MAX] [--not-before Z --not-after Z]" >&2; exit 2; }

out=""
team="team1"
days=30
domains="0-232"
not_before=""
not_after=""
fleet_uavs=()
fleet_ugvs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) [ $# -ge 2 ] || die_usage "--out needs a value"; out="$2"; shift 2 ;;
    --team) [ $# -ge 2 ] || die_usage "--team needs a value"; team="$2"; shift 2 ;;
    --days) [ $# -ge 2 ] || die_usage "--days needs a value"; days="$2"; shift 2 ;;
    --domains) [ $# -ge 2 ] || die_usage "--domains needs a value"; domains="$2"; shift 2 ;;
    --not-before) [ $# -ge 2 ] || die_usage "--not-before needs a value"; not_before="$2"; shift 2 ;;
    --not-after) [ $# -ge 2 ] || die_usage "--not-after needs a value"; not_after="$2"; shift 2 ;;
    --uavs) [ $# -ge 2 ] || die_usage "--uavs needs a value"; read -r -a fleet_uavs <<< "$2"; shift 2 ;;
    --ugvs) [ $# -ge 2 ] || die_usage "--ugvs needs a value"; read -r -a fleet_ugvs <<< "$2"; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) die_usage "unknown argument \"$1\"" ;;
  esac
done
[ -n "$out" ] || die_usage "--out DIR is required"
[[ "$team" =~ ^[A-Za-z0-9][A-Za-z0-9_.-]{0,62}$ ]] || die_usage "bad --team \"$team\" (letters, digits, . - _)"
for id in ${fleet_uavs[@]+"${fleet_uavs[@]}"} ${fleet_ugvs[@]+"${fleet_ugvs[@]}"}; do
  [[ "$id" =~ ^[A-Za-z0-9_.-]{1,64}$ ]] || die_usage "bad vehicle id \"$id\" (1-64 of letters, digits, . - _)"
  case "$id" in planner|uav|ugv|view) die_usage "vehicle id \"$id\" is a role's name" ;; esac
done
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] && [ "$days" -le 3650 ] || die_usage "bad --days \"$days\" (1..3650)"
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || die_usage "bad --domains \"$domains\" (MIN-MAX)"
dmin="${BASH_REMATCH[1]}"; dmax="${BASH_REMATCH[2]}"
[ "$dmin" -le "$dmax" ] && [ "$dmax" -le 232 ] || die_usage "bad --domains \"$domains\" (0 <= MIN <= MAX <= 232)"
zre='^[0-9]{14}Z$'
if [ -n "$not_before$not_after" ]; then
  [[ "$not_before" =~ $zre && "$not_after" =~ $zre ]] || die_usage "--not-before and --not-after go together, as YYYYMMDDHHMMSSZ"
else
  not_before="$(date -u +%Y%m%d%H%M%SZ)"
  not_after="$(date -u -d "+$days days" +%Y%m%d%H%M%SZ)"
fi
if [ -e "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ]; then
  echo "make_credentials: $out exists and is not empty; give a new folder" >&2
  exit 2
fi
command -v openssl >/dev/null 2>&1 || { echo "make_credentials: the openssl command is missing (Debian package openssl)" >&2; exit 1; }

mkdir -p "$(dirname "$out")"
tmp="$(mktemp -d "$out.tmp.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
trap 'echo "make_credentials: failed; nothing was written to $out" >&2' ERR
cd "$tmp"
quiet() { "$@" > openssl.log 2>&1 || { cat openssl.log >&2; return 1; }; }

# YYYYMMDDHHMMSSZ -> YYYY-MM-DDTHH:MM:SS (the permissions document's validity form, UTC)
iso() { echo "${1:0:4}-${1:4:2}-${1:6:2}T${1:8:2}:${1:10:2}:${1:12:2}"; }

# A small CA database so that identities get exactly the requested validity dates.
cat > ca.cnf <<EOF
[ ca ]
default_ca = rdv_ca
[ rdv_ca ]
database = index.txt
new_certs_dir = .
serial = serial
default_md = sha256
policy = any
unique_subject = no
copy_extensions = none
[ any ]
organizationName = supplied
commonName = supplied
[ identity ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
EOF
: > index.txt
echo 1000 > serial

make_ca() {  # $1 = name
  quiet openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
    -days "$days" -subj "/O=rdv/CN=rdv $1 CA $team" -keyout "$1_ca.key.pem" -out "$1_ca.pem" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature"
}
make_ca identity
make_ca permissions

subject_of() { openssl x509 -in "$1" -noout -subject -nameopt RFC2253 | sed 's/^subject=//'; }

domains_xml="<domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>"
# Each topic under both namings (docs/interop.md): rdv/NAME and, for processes run with --ros2,
# rt/rdv/NAME (ROS 2's DDS name of /rdv/NAME).
topic_list() { local t; for t in "$@"; do printf '            <topic>rdv/%s</topic>\n            <topic>rt/rdv/%s</topic>\n' "$t" "$t"; done; }

# What each role publishes and subscribes to (docs/distributed.md, Topics): nothing else.
publish_planner=(mission_announcement uav_command rendezvous_plan mission_event checkpoint_restore)
subscribe_planner=(uav_state ugv_state rendezvous_status rendezvous_request mission_event checkpoint_copy)
publish_uav=(uav_state rendezvous_status rendezvous_request mission_event checkpoint_copy)
subscribe_uav=(mission_announcement uav_command rendezvous_status checkpoint_restore)
publish_ugv=(ugv_state rendezvous_status mission_event checkpoint_copy)
subscribe_ugv=(mission_announcement uav_state uav_command rendezvous_plan checkpoint_restore)
# rdv_view (docs/view.md): reads every mission topic (not the vehicles' checkpoint copies), writes none.
publish_view=()
subscribe_view=(mission_announcement uav_state ugv_state uav_command rendezvous_plan rendezvous_status rendezvous_request
                mission_event)

# One protected topic rule per naming mode: the native names rdv/* and ROS 2's rt/rdv/* (docs/interop.md).
# Each sample is encrypted once, as its serialized payload (data_protection_kind ENCRYPT: AES-GCM,
# confidentiality and an authentication tag the receiver checks): the one layer Fast DDS 2.9 enforces
# when it receives (a clear submessage or RTPS message it takes as clear, whatever the governance
# says: a forged clear sample fails only on the payload's tag; tests/unit/dds/security_test.cpp,
# Security.AForgedClearSample...). No second layer on the submessage (metadata_protection_kind) nor
# a third on the whole RTPS message (rtps_protection_kind, below): what they would add, and why that
# is not needed here: docs/security.md, "Protection kinds".
topic_rules_xml=""
for expression in 'rdv/*' 'rt/rdv/*'; do
  topic_rules_xml+="
        <topic_rule>
          <topic_expression>$expression</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>"
done

cat > governance.xml <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains_xml
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
$topic_rules_xml
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF

sign() {  # $1 = document.xml -> document.p7s, S/MIME-signed by the permissions CA
  quiet openssl smime -sign -in "$1" -text -out "${1%.xml}.p7s" -signer permissions_ca.pem -inkey permissions_ca.key.pem
}
sign governance.xml

# The roles, then a fleet's vehicles (each with its kind's permissions).
kind_of() {
  local id
  for id in ${fleet_uavs[@]+"${fleet_uavs[@]}"}; do [ "$id" = "$1" ] && { echo uav; return; }; done
  for id in ${fleet_ugvs[@]+"${fleet_ugvs[@]}"}; do [ "$id" = "$1" ] && { echo ugv; return; }; done
  echo "$1"
}
for role in planner uav ugv view ${fleet_uavs[@]+"${fleet_uavs[@]}"} ${fleet_ugvs[@]+"${fleet_ugvs[@]}"}; do
  kind="$(kind_of "$role")"
  quiet openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
    -subj "/O=rdv/CN=rdv-$role-$team" -keyout "$role.key.pem" -out "$role.csr.pem"
  quiet openssl ca -batch -config ca.cnf -extensions identity -cert identity_ca.pem -keyfile identity_ca.key.pem \
    -startdate "$not_before" -enddate "$not_after" -in "$role.csr.pem" -out "$role.cert.pem" -notext
  pub="publish_$kind[@]"; sub="subscribe_$kind[@]"
  publish_rule=""  # a role that publishes nothing has no <publish> rule at all
  pubs=("${!pub}")
  if [ "${#pubs[@]}" -gt 0 ]; then
    publish_rule="<publish>
          <topics>
$(topic_list "${!pub}")
          </topics>
        </publish>"
  fi
  cat > "$role.permissions.xml" <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="rdv-$role-$team">
      <subject_name>$(subject_of "$role.cert.pem")</subject_name>
      <validity>
        <not_before>$(iso "$not_before")</not_before>
        <not_after>$(iso "$not_after")</not_after>
      </validity>
      <allow_rule>
        $domains_xml
        $publish_rule
        <subscribe>
          <topics>
$(topic_list "${!sub}")
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$role.permissions.xml"
  rm -f "$role.csr.pem"
done
rm -f ca.cnf index.txt* serial* ./*.pem.old ./10[0-9A-F][0-9A-F].pem openssl.log
chmod 600 ./*.key.pem
cd - >/dev/null
mkdir -p "$out"
mv "$tmp"/* "$out"/
echo "make_credentials: team $team, domains $dmin-$dmax, valid $(iso "$not_before") .. $(iso "$not_after") UTC: $out"
