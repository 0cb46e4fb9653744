#!/usr/bin/env bash
# What the secured set puts on the wire (docs/security.md), captured over UDP
# with tshark: the set runs with --transport udp, an observer echoes the robot
# states it receives (decrypted, with its credentials), and every one of them
# is looked for in the capture as its 56 bytes p_WB + q_WB, little-endian
# doubles as serialized. The plain set first, the same way: there the states
# are in the capture, in DATA submessages of user writers, and no secure
# submessage (so the test can fail). Secured: none of the states is in the
# capture, no DATA comes from a user or discovery endpoint writer (only the
# participant announcements, SPDP, and the authentication handshake, which
# DDS Security sends in clear), and the RTPS messages are SRTPS_PREFIX /
# SEC_BODY / SRTPS_POSTFIX. Exit 77 (skip) without tshark or capture rights.
#   security_capture.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"
command -v tshark >/dev/null || { it_log "SKIP: tshark not installed (deploy/install-deps.sh)"; exit 77; }
[ "$(id -u)" -eq 0 ] || { it_log "SKIP: capturing needs root"; exit 77; }

# RTPS ports of a domain: 7400 + 250 * domain + 0..249 (participant ids < 120).
P0=$((7400 + 250 * DOMAIN))
capture_start() {  # capture_start FILE: tshark on every interface, this domain's ports
  tshark -i any -f "udp portrange $P0-$((P0 + 249))" -w "$1" >"$1.tshark" 2>&1 &
  tshark_pid=$!
  it_cleanup_hooks+=("kill $tshark_pid 2>/dev/null")
  for _ in $(seq 1 100); do grep -q "Capturing on" "$1.tshark" 2>/dev/null && break; sleep 0.1; done
}
capture_stop() { sleep 0.5; kill -INT "$tshark_pid" 2>/dev/null; wait "$tshark_pid" 2>/dev/null || true; }

# scan NAME: what the capture NAME.pcap holds of the states echoed into NAME-echo.out.
scan() {
  "$PY" - "$logs/$1.pcap" "$logs/$1-echo.out" >"$logs/$1-scan.json" <<'PYEOF'
import collections, json, struct, subprocess, sys
pcap, echo = sys.argv[1], sys.argv[2]
data = open(pcap, "rb").read()
states = [json.loads(l)["sample"] for l in open(echo) if l.strip()]
found = sum(1 for s in states if struct.pack("<7d", *(s["p_WB"] + s["q_WB"])) in data)
def fields(*args):
    out = subprocess.run(["tshark", "-r", pcap, "-T", "fields"] + list(args), stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, universal_newlines=True).stdout
    return [v for line in out.splitlines() for v in line.split(",") if v]
ids = collections.Counter(fields("-e", "rtps.sm.id"))
writers = collections.Counter(fields("-Y", "rtps.sm.id == 0x15", "-e", "rtps.sm.wrEntityId"))
print(json.dumps({"bytes": len(data), "states_echoed": len(states), "states_in_capture": found,
                  "submessages": dict(ids), "data_writers": dict(writers)}))
PYEOF
  it_log "$1: $(cat "$logs/$1-scan.json")"
}

# observe NAME ARGS...: an observer echoing 200 robot states while the set runs.
observe() {
  local name=$1
  shift
  timeout 30 "$BIN/stance-spy" --domain "$DOMAIN" --transport udp "$@" echo stance/robot_state \
    --count 200 --seconds 20 >"$logs/$name-echo.out" 2>"$logs/$name-echo.err" || true
}

# 1. The plain set over UDP.
capture_start "$logs/plain.pcap"
start_set "$SETS/local-lockstep.json" --transport udp --duration 2
observe plain
finish_set
capture_stop
plain_rc=$launch_rc
scan plain
P='json.load(open(os.path.join(logs, "plain-scan.json")))'
check "plain: the set ran (launcher exit 0)" "$plain_rc == 0"
check "plain: 200 states echoed, every one of them in the capture" \
  "$P['states_echoed'] == 200 and $P['states_in_capture'] == 200"
check "plain: DATA from user writers (entity kind 0x02/0x03), no SRTPS_PREFIX" \
  "sum(n for w, n in $P['data_writers'].items() if w[-2:] in ('02', '03')) > 1000 and $P['submessages'].get('0x33', 0) == 0"
rm -f "$logs/plain.pcap"

# 2. The secured set over UDP (credentials made in the log folder).
rm -f "$logs/summary.json" "$logs/launch.json" "$logs"/*.log  # start_set waits for a new sim.log
capture_start "$logs/secure.pcap"
start_set "$SETS/local-secure.json" --transport udp --duration 3
observe secure --security "$logs/security"
finish_set
capture_stop
scan secure
show_results
J='json.load(open(os.path.join(logs, "secure-scan.json")))'
check "secure: the set ran and stood (launcher exit 0)" 'rc == 0 and S.get("verdict") == "stood" and S.get("missed_ticks") == 0'
check "secure: the capture holds the run (> 10000 RTPS messages, > 20 MB)" \
  "$J['submessages'].get('0x33', 0) > 10000 and $J['bytes'] > 20e6"
check "secure: the observer echoed 200 decrypted states; none of them is in the capture" \
  "$J['states_echoed'] == 200 and $J['states_in_capture'] == 0"
check "secure: RTPS messages protected: SRTPS_PREFIX, SEC_BODY and SRTPS_POSTFIX" \
  "$J['submessages'].get('0x33', 0) > 10000 and $J['submessages'].get('0x30', 0) >= $J['submessages'].get('0x33', 0) and $J['submessages'].get('0x34', 0) == $J['submessages'].get('0x33', 0)"
check "secure: DATA in clear only from SPDP (0x000100c2) and the authentication handshake (0x000201c3)" \
  "set($J['data_writers']) <= {'0x000100c2', '0x000201c3'} and $J['data_writers'].get('0x000100c2', 0) > 0"
rm -f "$logs/secure.pcap"
it_finish
