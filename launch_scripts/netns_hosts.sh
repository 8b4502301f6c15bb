#!/usr/bin/env bash
# Three "hosts" on one machine: the planner, the UAV and the UGV each in a Linux network
# namespace of its own, joined by veth pairs to a bridge in a fourth namespace. Between them
# only UDP unicast over those links: no loopback, no shared memory, no multicast. Each host gets
# a Fast DDS XML profile (participant profile "rdv") that binds its own address and discovers
# the others through initial peers, for the processes' --dds-profile option.
#
# Usage (as root):
#   netns_hosts.sh up      [--tag T] [--subnet A.B.C] [--dir D]  create; profiles in D (default out/netns-T)
#                          [--discovery-server]                  and start a Fast DDS discovery server (id 0,
#                                                                fast-discovery-server -x D/discovery_server.xml,
#                                                                fastdds-tools) in the planner's namespace on
#                                                                A.B.C.1:11811: give every process
#                                                                --discovery-server A.B.C.1:11811
#   netns_hosts.sh down    [--tag T]                             stop tag T's discovery server, remove its namespaces
#   netns_hosts.sh cut     HOST [--tag T] [--for S]              take HOST's link down (at the bridge);
#                                                                with --for, bring it back after S seconds
#   netns_hosts.sh restore HOST [--tag T]                        bring it back up
#   netns_hosts.sh exec    HOST [--tag T] -- CMD [ARGS...]       run CMD inside HOST's namespace
#   netns_hosts.sh status  [--tag T]                             namespaces, addresses, link states
# HOST is planner, uav or ugv. Namespaces are named T-br, T-planner, T-uav, T-ugv (default tag
# "rdv"); the addresses A.B.C.1 (planner), .2 (uav), .3 (ugv) exist only inside them (default
# subnet 10.213.0). `up` removes a half-made set again when a step fails; `down` is idempotent.
# Exit: 0 done, 1 a step failed (its error is printed), 2 bad usage.
set -Eeuo pipefail

hosts=(planner uav ugv)
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

die_usage() { echo "netns_hosts: $*" >&2; echo "usage: netns_hosts.sh up|down|cut|restore|exec|status [HOST] [--tag T] [--subnet A.B.C] [--dir D] [-- CMD...]" >&2; exit 2; }
fail() { echo "netns_hosts: $*" >&2; exit 1; }

[ $# -ge 1 ] || die_usage "missing command"
cmd="$1"; shift
host=""
case "$cmd" in
  cut|restore|exec) [ $# -ge 1 ] || die_usage "$cmd needs a HOST (planner, uav or ugv)"; host="$1"; shift ;;
  up|down|status) ;;
  -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
  *) die_usage "unknown command \"$cmd\"" ;;
esac
if [ -n "$host" ]; then
  case " ${hosts[*]} " in *" $host "*) ;; *) die_usage "unknown host \"$host\" (expected planner, uav or ugv)" ;; esac
fi

tag="rdv"
subnet="10.213.0"
dir=""
cut_for=""
discovery_server=0
exec_cmd=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tag) [ $# -ge 2 ] || die_usage "--tag needs a value"; tag="$2"; shift 2 ;;
    --subnet) [ $# -ge 2 ] || die_usage "--subnet needs a value"; subnet="$2"; shift 2 ;;
    --dir) [ $# -ge 2 ] || die_usage "--dir needs a value"; dir="$2"; shift 2 ;;
    --for) [ $# -ge 2 ] || die_usage "--for needs a value"; cut_for="$2"; shift 2 ;;
    --discovery-server) discovery_server=1; shift ;;
    --) shift; exec_cmd=("$@"); break ;;
    *) die_usage "unknown argument \"$1\"" ;;
  esac
done
[[ "$tag" =~ ^[A-Za-z0-9][A-Za-z0-9_-]{0,30}$ ]] || die_usage "bad --tag \"$tag\" (letters, digits, - and _, at most 31)"
[[ "$subnet" =~ ^(10|172|192)\.[0-9]{1,3}\.[0-9]{1,3}$ ]] || die_usage "bad --subnet \"$subnet\" (three octets of a private range, e.g. 10.213.0)"
[ -n "$dir" ] || dir="$root/out/netns-$tag"
if [ "$discovery_server" = 1 ] && [ "$cmd" != up ]; then die_usage "--discovery-server goes with up"; fi
if [ -n "$cut_for" ]; then
  [ "$cmd" = cut ] || die_usage "--for goes with cut"
  [[ "$cut_for" =~ ^[0-9]+(\.[0-9]+)?$ ]] || die_usage "bad --for \"$cut_for\" (seconds)"
fi

ns() { echo "$tag-$1"; }
addr_of() {
  case "$1" in planner) echo "$subnet.1" ;; uav) echo "$subnet.2" ;; ugv) echo "$subnet.3" ;; esac
}
need_root() {
  [ "$(id -u)" -eq 0 ] || fail "needs root (ip netns); run as root or with sudo"
  command -v ip >/dev/null 2>&1 || fail "the ip command is missing (Debian package iproute2)"
}
ns_exists() { ip netns list 2>/dev/null | awk '{print $1}' | grep -qx "$1"; }

# The discovery server's pid file (by tag, so that `down` finds it whatever --dir was).
ds_port=11811
ds_pidfile() { echo "${RDV_NETNS_RUN_DIR:-/run}/rdv-netns-$tag.discovery-server.pid"; }
stop_discovery_server() {
  local f pid
  f="$(ds_pidfile)"
  [ -f "$f" ] || return 0
  pid="$(cat "$f" 2>/dev/null || true)"
  # Only the process this script started: its pid, and still the server in that namespace.
  if [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] && tr '\0' ' ' < "/proc/$pid/cmdline" | grep -q '^[^ ]*fast-discovery-server '; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.02; done
    kill -KILL "$pid" 2>/dev/null || true
    echo "netns_hosts: discovery server (pid $pid) stopped"
  fi
  rm -f "$f"
}
start_discovery_server() {
  local bin addr log pid
  bin="$(command -v fast-discovery-server || true)"
  if [ -z "$bin" ]; then
    echo "netns_hosts: fast-discovery-server is missing (Debian package fastdds-tools: launch_scripts/setup.sh --discovery-server)" >&2
    return 1
  fi
  addr="$(addr_of planner)"
  log="$dir/discovery_server.log"
  # The server's own profile: UDPv4 on the planner host's address only (no SHM, no other
  # interface), like the hosts' profiles. Started with `-i 0 -l ADDR -p PORT` alone (Fast DDS's
  # default transports) it was not reached from the other namespaces.
  cat > "$dir/discovery_server.xml" <<EOF
<?xml version="1.0" encoding="UTF-8" ?>
<!-- Generated by launch_scripts/netns_hosts.sh, tag "$tag": the Fast DDS discovery server (id 0,
     GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41) on $addr:$ds_port, UDPv4 on that address only. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rdv_netns_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>$addr</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="rdv_discovery_server" is_default_profile="true">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>rdv_netns_udp</transport_id></userTransports>
        <builtin>
          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>$addr</address><port>$ds_port</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
EOF
  ip netns exec "$(ns planner)" setsid "$bin" -x "$dir/discovery_server.xml" < /dev/null > "$log" 2>&1 &
  pid=$!
  echo "$pid" > "$(ds_pidfile)"
  for _ in $(seq 1 200); do
    grep -q 'Server is running' "$log" 2>/dev/null && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.05
  done
  if ! kill -0 "$pid" 2>/dev/null || ! grep -q 'Server is running' "$log"; then
    echo "netns_hosts: the discovery server did not start in $(ns planner): $(tail -1 "$log" 2>/dev/null)" >&2
    return 1
  fi
  echo "netns_hosts: discovery server in namespace $(ns planner) at $addr:$ds_port (pid $pid, log $log): give every process --discovery-server $addr:$ds_port"
}

down() {
  stop_discovery_server
  # Deleting a namespace deletes the veth ends inside it and with them their peers.
  for n in "${hosts[@]}" br; do
    if ns_exists "$(ns "$n")"; then ip netns del "$(ns "$n")" || true; fi
  done
}

# The Fast DDS profile of one host: UDPv4 on its own address only, builtin transports (SHM,
# all interfaces) off, metatraffic unicast on its address, initial peers = all three hosts
# (itself included, so a second process on one host is found as well).
write_profile() {
  local h="$1" self
  self="$(addr_of "$h")"
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8" ?>
<!-- Generated by launch_scripts/netns_hosts.sh for host "$h" ($self), tag "$tag".
     Participant profile "rdv": UDPv4 unicast on $self only, no SHM, no multicast; the other
     hosts are found through the initial peers below. For three real machines write the same
     file on each with its own address in interfaceWhiteList / metatrafficUnicastLocatorList
     and all three addresses as initial peers. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rdv_netns_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>$self</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>4</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="rdv">
      <rtps>
        <name>rdv</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>rdv_netns_udp</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>$self</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
EOF
    for p in "${hosts[@]}"; do
      echo "            <locator><udpv4><address>$(addr_of "$p")</address></udpv4></locator>"
    done
    cat <<EOF
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>$self</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
EOF
  } > "$dir/$h.xml.tmp"
  mv "$dir/$h.xml.tmp" "$dir/$h.xml"
}

up() {
  if ns_exists "$(ns br)"; then fail "namespaces of tag \"$tag\" exist already (netns_hosts.sh down --tag $tag)"; fi
  trap 'echo "netns_hosts: setup failed; removing what was made" >&2; down' ERR
  ip netns add "$(ns br)"
  ip -n "$(ns br)" link set lo up
  ip -n "$(ns br)" link add br0 type bridge
  ip -n "$(ns br)" link set br0 up
  for h in "${hosts[@]}"; do
    ip netns add "$(ns "$h")"
    ip -n "$(ns "$h")" link set lo up
    # Both ends are created inside their namespaces: nothing appears in the caller's namespace.
    ip link add eth0 netns "$(ns "$h")" type veth peer name "v-$h" netns "$(ns br)"
    ip -n "$(ns br)" link set "v-$h" master br0
    ip -n "$(ns br)" link set "v-$h" up
    ip -n "$(ns "$h")" addr add "$(addr_of "$h")/24" dev eth0
    ip -n "$(ns "$h")" link set eth0 up
  done
  trap - ERR
  mkdir -p "$dir"
  for h in "${hosts[@]}"; do write_profile "$h"; done
  for h in "${hosts[@]}"; do
    echo "netns_hosts: $h in namespace $(ns "$h") at $(addr_of "$h"), Fast DDS profile $dir/$h.xml"
  done
  if [ "$discovery_server" = 1 ]; then
    start_discovery_server || { down; exit 1; }
  fi
}

link() {  # $1 = up|down: the bridge side of the host's veth, as if its cable were pulled
  ns_exists "$(ns br)" || fail "no namespaces of tag \"$tag\" (netns_hosts.sh up --tag $tag)"
  ip -n "$(ns br)" link set "v-$host" "$1"
  echo "netns_hosts: link of $host $1"
}

case "$cmd" in
  up) need_root; up ;;
  down) need_root; down ;;
  cut)
    need_root
    link down
    if [ -n "$cut_for" ]; then
      sleep "$cut_for"
      link up
    fi
    ;;
  restore) need_root; link up ;;
  exec)
    need_root
    [ ${#exec_cmd[@]} -gt 0 ] || die_usage "exec needs -- CMD"
    ns_exists "$(ns "$host")" || fail "no namespace $(ns "$host") (netns_hosts.sh up --tag $tag)"
    exec ip netns exec "$(ns "$host")" "${exec_cmd[@]}"
    ;;
  status)
    need_root
    for h in "${hosts[@]}"; do
      if ns_exists "$(ns "$h")"; then
        state="$(ip -n "$(ns br)" -o link show "v-$h" 2>/dev/null | grep -o 'state [A-Z]*' || echo 'state ?')"
        echo "$h: namespace $(ns "$h"), $(addr_of "$h"), link $state"
      else
        echo "$h: no namespace $(ns "$h")"
      fi
    done
    ;;
esac
