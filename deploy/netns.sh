#!/usr/bin/env bash
# Two network namespaces joined by a veth pair, for running a stance set
# "across hosts" on one machine (deploy/sets/netns-udp.json, docs/launch.md):
#
#   <prefix>-plant   veth <plant-if>  10.77.0.1/24   (the simulator)
#   <prefix>-ctrl    veth <ctrl-if>   10.77.0.2/24   (the controller stages)
#
# In each namespace: loopback up, and a multicast route 224.0.0.0/4 via the
# veth, so DDS discovery (SPDP multicast, 239.255.0.1) crosses the pair; a
# namespace has no default route, and without this route sending to a
# multicast group fails with "Network is unreachable".
#
#   deploy/netns.sh up|down|status|check [--prefix NAME] [--subnet A.B.C]
#
#   up      create (idempotent: what exists is kept, what is missing is added)
#   down    delete both namespaces (and with them the veth pair); idempotent
#   status  print the namespaces, addresses and routes; exit 0 when up
#   check   unicast and multicast UDP across the pair, both directions
#           (python3), plus ping when it is installed; exit 0 when all pass
#
# --prefix  namespace name prefix (default "stance": stance-plant, stance-ctrl);
#           give each parallel user its own prefix.
# --subnet  first three octets of the /24 (default 10.77.0). Addresses live
#           inside the namespaces only, so two pairs may use the same subnet.
#
# Needs root (CAP_NET_ADMIN and CAP_SYS_ADMIN). Exit codes: 0 ok, 1 failure,
# 2 usage, 3 not permitted (not root, or the kernel refused to create a
# namespace), 4 (status/check) not up or a check failed.
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed -e '/^set -euo/d' -e 's/^# \{0,1\}//'
}

cmd=""
prefix="stance"
subnet="10.77.0"
while [ $# -gt 0 ]; do
  case "$1" in
    up|down|status|check) [ -z "$cmd" ] || { echo "netns.sh: one command only" >&2; exit 2; }; cmd=$1 ;;
    --prefix) [ $# -ge 2 ] || { echo "netns.sh: --prefix needs a value" >&2; exit 2; }; prefix=$2; shift ;;
    --prefix=*) prefix=${1#--prefix=} ;;
    --subnet) [ $# -ge 2 ] || { echo "netns.sh: --subnet needs a value" >&2; exit 2; }; subnet=$2; shift ;;
    --subnet=*) subnet=${1#--subnet=} ;;
    -h|--help) usage; exit 0 ;;
    *) echo "netns.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
[ -n "$cmd" ] || { usage >&2; exit 2; }
if ! [[ "$prefix" =~ ^[A-Za-z0-9][A-Za-z0-9_.-]*$ ]]; then
  echo "netns.sh: bad --prefix '$prefix' (letters, digits, '.', '_', '-')" >&2; exit 2
fi
if ! [[ "$subnet" =~ ^[0-9]{1,3}\.[0-9]{1,3}\.[0-9]{1,3}$ ]]; then
  echo "netns.sh: bad --subnet '$subnet' (expected A.B.C, e.g. 10.77.0)" >&2; exit 2
fi

ns_plant="$prefix-plant"
ns_ctrl="$prefix-ctrl"
ip_plant="$subnet.1"
ip_ctrl="$subnet.2"
# Interface names are at most 15 characters; long prefixes get a hashed name.
if [ ${#prefix} -le 13 ]; then
  if_plant="$prefix-p"; if_ctrl="$prefix-c"
else
  h=$(printf '%s' "$prefix" | cksum | cut -d' ' -f1)
  h=${h:0:10}
  if_plant="vst${h}p"; if_ctrl="vst${h}c"
fi

need_root() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "netns.sh: '$cmd' needs root (CAP_NET_ADMIN, CAP_SYS_ADMIN): run it with sudo" >&2
    exit 3
  fi
  command -v ip >/dev/null || { echo "netns.sh: 'ip' (iproute2) not found" >&2; exit 1; }
}

ns_exists() { ip netns list 2>/dev/null | awk '{print $1}' | grep -qx "$1"; }
in_ns() { ip netns exec "$1" "${@:2}"; }

add_ns() {
  local ns=$1 err
  ns_exists "$ns" && return 0
  if ! err=$(ip netns add "$ns" 2>&1); then
    echo "netns.sh: ip netns add $ns: $err" >&2
    case "$err" in
      *ermission*|*"not permitted"*) exit 3 ;;
      *) exit 1 ;;
    esac
  fi
}

do_up() {
  need_root
  add_ns "$ns_plant"
  add_ns "$ns_ctrl"
  # The veth pair: create it in the plant namespace when neither end exists.
  if ! in_ns "$ns_plant" ip link show "$if_plant" >/dev/null 2>&1; then
    # A half-made pair (one end left over) is removed first.
    in_ns "$ns_ctrl" ip link del "$if_ctrl" >/dev/null 2>&1 || true
    ip link del "$if_plant" >/dev/null 2>&1 || true
    ip link add "$if_plant" type veth peer name "$if_ctrl"
    ip link set "$if_plant" netns "$ns_plant"
    ip link set "$if_ctrl" netns "$ns_ctrl"
  fi
  local ns ifc addr
  for side in plant ctrl; do
    if [ $side = plant ]; then ns=$ns_plant ifc=$if_plant addr=$ip_plant
    else ns=$ns_ctrl ifc=$if_ctrl addr=$ip_ctrl; fi
    in_ns "$ns" ip link set lo up
    in_ns "$ns" ip addr replace "$addr/24" dev "$ifc"
    in_ns "$ns" ip link set "$ifc" up multicast on
    in_ns "$ns" ip route replace 224.0.0.0/4 dev "$ifc"
  done
  echo "netns.sh: up: $ns_plant ($if_plant $ip_plant/24) <-> $ns_ctrl ($if_ctrl $ip_ctrl/24), multicast 224.0.0.0/4 routed on the veth"
}

do_down() {
  need_root
  local ns
  for ns in "$ns_plant" "$ns_ctrl"; do
    if ns_exists "$ns"; then
      # Processes still inside keep the namespace alive after deletion; say so.
      local pids
      pids=$(ip netns pids "$ns" 2>/dev/null | tr '\n' ' ' || true)
      [ -z "$pids" ] || echo "netns.sh: warning: processes still in $ns: $pids" >&2
      ip netns del "$ns"
    fi
  done
  # The veth ends vanish with their namespaces; a leftover in the root one is removed.
  ip link del "$if_plant" >/dev/null 2>&1 || true
  echo "netns.sh: down: $ns_plant, $ns_ctrl removed"
}

is_up() {
  ns_exists "$ns_plant" && ns_exists "$ns_ctrl" &&
    in_ns "$ns_plant" ip -4 addr show dev "$if_plant" 2>/dev/null | grep -q "inet $ip_plant/" &&
    in_ns "$ns_ctrl" ip -4 addr show dev "$if_ctrl" 2>/dev/null | grep -q "inet $ip_ctrl/" &&
    in_ns "$ns_plant" ip route show 224.0.0.0/4 2>/dev/null | grep -q "dev $if_plant" &&
    in_ns "$ns_ctrl" ip route show 224.0.0.0/4 2>/dev/null | grep -q "dev $if_ctrl"
}

do_status() {
  need_root
  local ns ifc
  for side in plant ctrl; do
    if [ $side = plant ]; then ns=$ns_plant ifc=$if_plant; else ns=$ns_ctrl ifc=$if_ctrl; fi
    if ns_exists "$ns"; then
      echo "== $ns =="
      in_ns "$ns" ip -br addr show 2>/dev/null || true
      in_ns "$ns" ip route show 2>/dev/null | sed 's/^/route: /' || true
      local pids
      pids=$(ip netns pids "$ns" 2>/dev/null | tr '\n' ' ' || true)
      echo "processes: ${pids:-none}"
    else
      echo "== $ns: absent =="
    fi
  done
  if is_up; then echo "netns.sh: $prefix is up"; else echo "netns.sh: $prefix is not (fully) up"; exit 4; fi
}

# UDP over the pair with python3 sockets: a receiver in one namespace, a
# sender in the other, unicast to the peer's address and multicast to
# 239.255.0.1 (the DDS default discovery group), in both directions.
udp_probe() {
  local from_ns=$1 to_ns=$2 to_ip=$3 mode=$4 port=$5
  local group=239.255.0.1 dest
  if [ "$mode" = multicast ]; then dest=$group; else dest=$to_ip; fi
  local out
  out=$(mktemp)
  in_ns "$to_ns" python3 - "$mode" "$group" "$port" >"$out" 2>&1 <<'EOF' &
import socket, struct, sys
mode, group, port = sys.argv[1], sys.argv[2], int(sys.argv[3])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
s.bind(("", port))
if mode == "multicast":
    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
                 struct.pack("4s4s", socket.inet_aton(group), socket.inet_aton("0.0.0.0")))
s.settimeout(3.0)
print("ready", flush=True)
try:
    data, addr = s.recvfrom(1500)
    print("got %r from %s" % (data.decode(), addr[0]))
except socket.timeout:
    print("timeout")
    sys.exit(1)
EOF
  local rpid=$!
  for _ in $(seq 50); do grep -q ready "$out" 2>/dev/null && break; sleep 0.05; done
  in_ns "$from_ns" python3 - "$dest" "$port" <<'EOF'
import socket, sys, time
dest, port = sys.argv[1], int(sys.argv[2])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
for _ in range(10):
    s.sendto(b"stance-probe", (dest, port))
    time.sleep(0.1)
EOF
  local rc=0
  wait $rpid || rc=$?
  local result
  result=$(grep -v '^ready' "$out" || true)
  rm -f "$out"
  if [ $rc -eq 0 ]; then
    echo "ok    $mode $from_ns -> $to_ns ($dest:$port): $result"
  else
    echo "FAIL  $mode $from_ns -> $to_ns ($dest:$port): $result"
  fi
  return $rc
}

do_check() {
  need_root
  command -v python3 >/dev/null || { echo "netns.sh: check needs python3" >&2; exit 1; }
  if ! is_up; then echo "netns.sh: $prefix is not up (deploy/netns.sh up --prefix $prefix)" >&2; exit 4; fi
  local fails=0
  if command -v ping >/dev/null; then
    if in_ns "$ns_plant" ping -c 2 -W 1 "$ip_ctrl" >/dev/null 2>&1; then echo "ok    ping $ns_plant -> $ip_ctrl"
    else echo "FAIL  ping $ns_plant -> $ip_ctrl"; fails=$((fails + 1)); fi
  fi
  local port=$((20000 + RANDOM % 20000))
  udp_probe "$ns_plant" "$ns_ctrl" "$ip_ctrl" unicast "$port" || fails=$((fails + 1))
  udp_probe "$ns_ctrl" "$ns_plant" "$ip_plant" unicast "$((port + 1))" || fails=$((fails + 1))
  udp_probe "$ns_plant" "$ns_ctrl" "$ip_ctrl" multicast "$((port + 2))" || fails=$((fails + 1))
  udp_probe "$ns_ctrl" "$ns_plant" "$ip_plant" multicast "$((port + 3))" || fails=$((fails + 1))
  # Multicast looped back inside one namespace (participants on one "host").
  udp_probe "$ns_ctrl" "$ns_ctrl" "$ip_ctrl" multicast "$((port + 4))" || fails=$((fails + 1))
  if [ $fails -eq 0 ]; then echo "netns.sh: check passed"; else echo "netns.sh: check: $fails failed"; exit 4; fi
}

case "$cmd" in
  up) do_up ;;
  down) do_down ;;
  status) do_status ;;
  check) do_check ;;
esac
