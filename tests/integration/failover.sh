#!/usr/bin/env bash
# Failover (issue 5): every controller stage runs with a hot standby
# (deploy/sets/local-failover.json: strength 10 and 5, the failover QoS's
# SHARED ownership, each stage input choosing its owner: bus::OwnerArbiter).
# The primary of STAGE is SIGKILLed 1.5 s (wall clock) into a lockstep run
# of 3 simulated seconds. The standby's output must take over with no tick
# lost and the robot must keep standing: the simulator sees the stage's
# instance switch from 10 to 5 once and for good, every tick around it had
# its command in time (the readers take the standby's output for the tick in
# flight 3 ms after it came, --takeover-ms), the simulator waited less than
# 20 ms for it, every standby stopped cleanly at the end, and the torque did
# not jump. Two times from the SIGKILL are
# printed: the next stage's first use of the standby's output, and the
# simulator's receipt of the first command through it; bench-set
# --failover measures them over many kills.
#   failover.sh STAGE --bin BUILD/bin [--domain OFFSET] [--keep]
victim=$1
shift
source "$(dirname "$0")/lib.sh"
it_name="failover_$victim"
it_init "$@"

run_set "$SETS/local-failover.json" --timing lockstep --duration 3 --kill "$victim@1.5"
show_results
show_covers
"$PY" - "$logs/summary.json" "$victim" "$logs/launch.json" <<'PYEOF' || true
import json, sys
s = json.load(open(sys.argv[1]))
last = [x for x in s.get("instance_switches", []) if x["stage"] == sys.argv[2]]
if last:
    x = last[-1]
    kill = next((k for k in json.load(open(sys.argv[3]))["kills"] if k["stage"] == sys.argv[2]), {})
    since_kill = lambda ns: (ns - kill["sent_monotonic_ns"]) * 1e-6 \
        if kill.get("sent_monotonic_ns") and ns > 0 else float("nan")
    print("[failover_%s] takeover: %s %d -> %d at tick %d: the standby's output first used %.2f ms "
          "and its command at the simulator %.2f ms after the SIGKILL; the simulator waited "
          "%.2f ms for that command" % (sys.argv[2], x["stage"], x["from"], x["to"], x["tick"],
                                        since_kill(x.get("used_monotonic_ns", 0)),
                                        since_kill(x["arrival_monotonic_ns"]), x["gap_ms"]))
PYEOF

sw='switches("'$victim'")'
check "launcher exit 5: the primary crashed, the run finished" 'rc == 5'
check "launch.json: only the primary $victim crashed, by SIGKILL" \
  'L["crashed"] == ["'$victim'"] and stage("'$victim'")["signal"] == 9'
check "every standby lived to the end and stopped cleanly" \
  'all(stage(n)["exit_code"] == 0 for n in ("estimator-standby", "phase1-standby", "phase2-standby", "actuation-standby"))'
check "summary: verdict stood, all 3000 ticks" 'S.get("verdict") == "stood" and S.get("ticks") == 3000'
near='ticks_near('"$sw"'[-1]["tick"])'
check "around the takeover (±50 ticks) every tick had its command in time, in normal mode" \
  'len('"$sw"') > 0 and len('"$near"') > 80 and all(r["command"] == "0" and r["mode"] == "0" for r in '"$near"')'
check "the $victim instance switched to the standby (10 -> 5) for good" \
  'len('"$sw"') > 0 and '"$sw"'[-1]["from"] == 10 and '"$sw"'[-1]["to"] == 5'
check "one instance switch in the run, the takeover (no flapping)" \
  'len(S.get("instance_switches", [])) == 1 and S.get("instance_switches_not_kept", 0) == 0'
check "the standby's $victim output drove the last ticks (> 500 commands)" \
  'get(S, "instances.'$victim'.5", 0) > 500'
check "the standby's command for the tick in flight came within 20 ms (3 ms takeover)" \
  ''"$sw"'[-1]["gap_ms"] < 20.0'
check "the first command through the standby came within 20 ms of the SIGKILL" \
  '0 < ('"$sw"'[-1]["arrival_monotonic_ns"] - L["kills"][0]["sent_monotonic_ns"]) * 1e-6 < 20.0'
check "the torque change at the takeover is no larger than between two normal ticks" \
  ''"$sw"'[-1]["dtau_dt_Nm_per_s"] <= S["max_dtau_dt_without_switch_Nm_per_s"]'
it_finish
