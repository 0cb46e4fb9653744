#!/usr/bin/env bash
# A hung stage, not a dead one (issue 19): the failover set
# (deploy/sets/local-failover.json, every controller stage with a standby),
# its STAGE's primary frozen with SIGSTOP 1.5 s into a 3 s lockstep run and
# continued 0.5 s later (stance-launch --freeze). The standby's output must
# take over by the takeover time (3 ms after the standby's tick in flight
# was the only one), and the primary, continued with stale ticks queued and
# a stronger ownership strength, must not get its input back: one instance
# switch in the run, for good, no tick lost, the robot standing, the frozen
# primary still alive and stopped cleanly at the end.
#   freeze_stage.sh STAGE --bin BUILD/bin [--domain OFFSET] [--keep]
victim=$1
shift
source "$(dirname "$0")/lib.sh"
it_name="freeze_$victim"
it_init "$@"

run_set "$SETS/local-failover.json" --timing lockstep --duration 3 --freeze "$victim@1.5:0.5"
show_results
show_covers

sw='switches("'$victim'")'
check "launcher exit 0: nothing crashed" 'rc == 0'
check "launch.json: SIGSTOP sent to the primary $victim, SIGCONT 0.5 s later" \
  'L["freezes"][0]["delivered"] and 0.4e9 < L["freezes"][0]["continued_monotonic_ns"] - L["freezes"][0]["stopped_monotonic_ns"] < 2e9'
check "the frozen primary lived to the end and stopped cleanly" 'stage("'$victim'")["exit_code"] == 0'
check "summary: verdict stood, all 3000 ticks" 'S.get("verdict") == "stood" and S.get("ticks") == 3000'
check "one instance switch in the run: $victim 10 -> 5, for good (the continued primary did not take it back)" \
  'S.get("instance_switches_not_kept", 0) == 0 and len(S.get("instance_switches", [])) == 1 and '"$sw"'[0]["from"] == 10 and '"$sw"'[0]["to"] == 5'
check "the standby's command for the tick in flight came within 20 ms of the previous one" \
  ''"$sw"'[0]["gap_ms"] < 20.0'
check "the first command through the standby came within 20 ms of the SIGSTOP" \
  '0 < ('"$sw"'[0]["arrival_monotonic_ns"] - L["freezes"][0]["stopped_monotonic_ns"]) * 1e-6 < 20.0'
near='ticks_near('"$sw"'[0]["tick"])'
check "around the takeover (±50 ticks) every tick had its command in time, in normal mode" \
  'len('"$near"') > 80 and all(r["command"] == "0" and r["mode"] == "0" for r in '"$near"')'
check "the standby's $victim output drove the rest of the run (> 1000 commands)" \
  'get(S, "instances.'$victim'.5", 0) > 1000'
it_finish
