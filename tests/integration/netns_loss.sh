#!/usr/bin/env bash
# Packet loss and delay on the link between the two "hosts" (issue 19, item
# 4): the netns set (deploy/sets/netns-udp.json: the simulator in one network
# namespace, the controller stages in the other, UDP, lockstep, 5 s of sway),
# with every UDP packet leaving either end of the veth pair dropped with
# probability 5 % and the others delayed 1 ms. This kernel has no netem (tc
# answers "Specified qdisc kind is unknown"), so deploy/link-fault does it
# with an iptables NFQUEUE rule and a user-space verdict loop, one per
# namespace; it reports what it did (packets, dropped, delay given).
# Asserted: the robot stands; the loss really happened (3-7 % of > 1000
# packets each way); and what it cost the ticks is counted, not hidden: every
# tick is accounted for as normal, fallback, safe or missed, and the numbers
# (missed ticks, safe and fallback ticks, the stages' stale/repeat counters,
# the worst command wait) are printed.
# Needs root and iptables; exit 77 (ctest SKIP) without.
#   netns_loss.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

NETNS="$REPO/deploy/netns.sh"
FAULT="$REPO/deploy/link-fault"
LOSS=0.05
DELAY_MS=1
prefix="flt$$"
if [ "$(id -u)" -ne 0 ]; then
  it_log "SKIP: needs root (network namespaces, iptables)"
  exit 77
fi
command -v iptables >/dev/null || { it_log "SKIP: no iptables (apt-get install iptables)"; exit 77; }
up_rc=0
"$NETNS" up --prefix "$prefix" >/dev/null || up_rc=$?
fault_pids=()
it_cleanup_hooks+=('for p in "${fault_pids[@]+"${fault_pids[@]}"}"; do kill -TERM $p 2>/dev/null; done; sleep 0.3' \
                   "\"$NETNS\" down --prefix $prefix >/dev/null")
if [ $up_rc -eq 3 ]; then
  it_log "SKIP: cannot create network namespaces here"
  exit 77
fi
[ $up_rc -eq 0 ] || { it_log "FAIL: netns.sh up exited $up_rc"; exit 1; }

# One fault injector per side (each namespace has its own NFQUEUE), seeded.
seed=1
for side in plant:p ctrl:c; do
  ns="$prefix-${side%%:*}" dev="$prefix-${side##*:}"
  "$PY" "$FAULT" --netns "$ns" --dev "$dev" --loss "$LOSS" --delay-ms "$DELAY_MS" --seed $seed \
    --stats "$logs/link-fault-${side%%:*}.json" 2>"$logs/link-fault-${side%%:*}.err" >/dev/null &
  fault_pids+=($!)
  seed=$((seed + 1))
done
for side in plant ctrl; do
  for _ in $(seq 1 100); do grep -q "^link-fault: on " "$logs/link-fault-$side.err" && break; sleep 0.1; done
  grep -q "^link-fault: on " "$logs/link-fault-$side.err" ||
    { it_log "FAIL: link-fault in $prefix-$side did not start: $(cat "$logs/link-fault-$side.err")"; exit 1; }
done

run_set "$IT_DIR/netns-lossy.json" --timing lockstep --duration 5 \
  --netns plant="$prefix-plant" --netns controller="$prefix-ctrl"
for p in "${fault_pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
for p in "${fault_pids[@]}"; do wait "$p" 2>/dev/null || true; done
fault_pids=()
show_results
for side in plant ctrl; do it_log "link-fault $side: $(cat "$logs/link-fault-$side.json" 2>/dev/null)"; done

fault() { echo 'json.load(open(os.path.join(logs, "link-fault-'$1'.json")))'; }
for side in plant ctrl; do
  check "link-fault on the $side side: > 1000 packets, 3-7 % dropped, the rest delayed >= ${DELAY_MS} ms (median)" \
    "$(fault $side)[\"packets\"] > 1000 and 0.03 <= $(fault $side)[\"loss_measured\"] <= 0.07 and $(fault $side)[\"delay_median_us\"] >= 1000 * $DELAY_MS"
done
check "launcher exit 0, nothing crashed" 'rc == 0 and L["crashed"] == []'
check "summary: verdict stood, all 5000 ticks" 'S.get("verdict") == "stood" and S.get("ticks") == 5000'
check "every tick is accounted for: normal + fallback + safe + missed == ticks" \
  'get(S, "modes.normal", -1) + get(S, "modes.fallback", 0) + get(S, "modes.safe", 0) + S.get("missed_ticks", 0) == S.get("ticks")'
check "the simulator's re-sends are counted: state_resends >= resent_ticks > 0 (loss did happen on its ticks)" \
  'S.get("state_resends", 0) >= S.get("resent_ticks", 0) > 0'
# The control topics are best effort (2026-12-25): a lost command is not
# sent again by Fast DDS, so the simulator gets a tick's command twice only
# when the first was late rather than lost (it counted some while they were
# reliable, none in the first best-effort run).
check "actuation answered repeated states by re-sending (repeats > 0); the simulator got no more extra commands than that (duplicate_commands <= repeats)" \
  'counters("actuation").get("repeats", 0) > 0 and S.get("duplicate_commands", 0) <= counters("actuation").get("repeats", 0)'
"$PY" - "$logs" <<'EOF'
import json, os, re, sys
logs = sys.argv[1]
S = json.load(open(os.path.join(logs, "summary.json")))
def counters(name):
    last = {}
    for line in open(os.path.join(logs, name + ".log"), errors="replace"):
        i = line.find("{")
        if i >= 0:
            try:
                o = json.loads(line[i:])
                if isinstance(o, dict): last = o
            except ValueError:
                pass
    return last
keys = ("ticks", "modes", "missed_ticks", "max_consecutive_missed", "safe_ticks", "fallback_ticks",
        "state_resends", "resent_ticks", "stale_commands", "duplicate_commands",
        "max_command_gap_ms", "wall_s", "real_time_factor")
print("[netns_loss] measured: sim " + ", ".join("%s %s" % (k, S.get(k)) for k in keys))
for st in ("estimator", "phase1", "phase2", "actuation"):
    c = counters(st)
    print("[netns_loss] measured: %s inputs %s outputs %s stale %s repeats %s safe %s fallbacks %s" % (
        st, c.get("inputs"), c.get("outputs"), c.get("stale"), c.get("repeats"), c.get("safe"),
        c.get("fallbacks")))
EOF
it_finish
