#!/usr/bin/env bash
# Hot swap (issue 5): 1 s (wall clock) into a lockstep run of 5 simulated
# seconds, the launcher starts a second instance of STAGE with a strength 10
# higher (stance-launch --swap STAGE@1), waits until it serves (its output is
# matched and written), lets both run 0.5 s, then retires the old one with
# SIGTERM. The simulator must see the stage's instance switch from 10 to 20
# with no tick lost around it (every tick within ±50 of the switch had its
# command in time, in normal mode: no missed, fallback or safe tick) and a
# torque change at the switch no larger than between two normal ticks.
#   hot_swap.sh STAGE --bin BUILD/bin [--domain OFFSET] [--keep]
victim=$1
shift
source "$(dirname "$0")/lib.sh"
it_name="hot_swap_$victim"
it_init "$@"

run_set "$SETS/local-lockstep.json" --timing lockstep --duration 5 --swap "$victim@1"
show_results
"$PY" - "$logs/summary.json" "$victim" <<'PYEOF' || true
import json, sys
s = json.load(open(sys.argv[1]))
for x in s.get("instance_switches", []):
    if x["stage"] == sys.argv[2]:
        print("[hot_swap_%s] switch %d -> %d at tick %d: waited %.2f ms, |dtau/dt| %.4g N*m/s "
              "(largest between normal ticks %.4g)" % (sys.argv[2], x["from"], x["to"], x["tick"],
              x["gap_ms"], x["dtau_dt_Nm_per_s"], s["max_dtau_dt_without_switch_Nm_per_s"]))
PYEOF

sw='switches("'$victim'")'
check "launcher exit 0: nothing crashed" 'rc == 0 and L["crashed"] == []'
check "launch.json: one swap, done" \
  'len(L["swaps"]) == 1 and L["swaps"][0]["status"].startswith("done") and L["swaps"][0]["new"] == "'$victim'-swap1"'
# Discovery: the new participant finds the set within one 250 ms announcement
# period (it used to wait up to 3 s: join_running_set.sh).
check "the new instance served within 1 s of its ready line" \
  'L["swaps"][0]["serving_t"] is not None and L["swaps"][0]["serving_t"] - L["swaps"][0]["ready_t"] < 1.0'
check "the old $victim stopped cleanly on the swap's SIGTERM" \
  'stage("'$victim'")["exit_code"] == 0 and stage("'$victim'")["stopped_by"] == "swap"'
check "the new instance ran to the end and stopped cleanly" \
  'stage("'$victim'-swap1")["exit_code"] == 0 and stage("'$victim'-swap1")["stopped_by"] == "sigterm"'
check "summary: verdict stood, all 5000 ticks" 'S.get("verdict") == "stood" and S.get("ticks") == 5000'
near='ticks_near('"$sw"'[0]["tick"])'
check "around the switch (±50 ticks) every tick had its command in time, in normal mode" \
  'len('"$sw"') == 1 and len('"$near"') > 80 and all(r["command"] == "0" and r["mode"] == "0" for r in '"$near"')'
check "exactly one switch of $victim, from 10 to 20" \
  'len('"$sw"') == 1 and '"$sw"'[0]["from"] == 10 and '"$sw"'[0]["to"] == 20'
check "the torque change at the switch is no larger than between two normal ticks" \
  ''"$sw"'[0]["dtau_dt_Nm_per_s"] <= S["max_dtau_dt_without_switch_Nm_per_s"]'
it_finish
