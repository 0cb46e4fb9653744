#!/usr/bin/env bash
# A controller stage is SIGKILLed 1.5 s (wall clock) into a lockstep run of
# 3 simulated seconds (tests/integration/kill-lockstep.json: short timeouts,
# so the ticks after the kill pass quickly; stance-launch --kill STAGE@1.5). The launcher must report the crash (launch.json crashed,
# exit code 5) while the rest of the set runs on, and the survivors must
# react as designed:
#   phase1, estimator killed  actuation goes to safe mode: safe_ticks > 0
#   phase2 killed             actuation falls back to Phase I: fallbacks > 0
#   actuation killed          the simulator misses commands: missed_ticks > 0
# The robot need not stand after the kill.
#   kill_stage.sh STAGE --bin BUILD/bin [--domain OFFSET] [--keep]
victim=$1
shift
source "$(dirname "$0")/lib.sh"
it_name="kill_$victim"
it_init "$@"

run_set "$IT_DIR/kill-lockstep.json" --kill "$victim@1.5"
show_results

check "launcher exit 5 (a stage crashed, the run finished)" 'rc == 5'
check "launch.json: $victim crashed, killed by SIGKILL, and only it" \
  'L["crashed"] == ["'$victim'"] and stage("'$victim'")["signal"] == 9 and stage("'$victim'")["stopped_by"] == "kill-option"'
check "the kill was sent 1.5 s after the simulator's run began (its ready line)" \
  'len(L["kills"]) == 1 and L["kills"][0]["delivered"] and stage("sim")["ready_s"] is not None and 1.45 <= L["kills"][0]["sent_t"] - L["kill_clock_s"] <= 2.0'
check "the crash was detected within 0.5 s of the kill" \
  '0 <= stage("'$victim'")["detected_at"] - L["kills"][0]["sent_t"] <= 0.5'
check "the launcher said so on stderr at once" \
  're.search(r"stage '$victim' \(pid \d+\) died: killed by signal 9 \(SIGKILL\) at t=[0-9.]+ s", open(os.path.join(logs, "launch.log")).read()) is not None'
check "the simulator finished its run (exit 0 or 4) and wrote its summary" \
  'L["sim_exit_code"] in (0, 4) and S != {}'
check "every other controller stage lived to the end and stopped cleanly on SIGTERM" \
  'all(s["exit_code"] == 0 and s["stopped_by"] == "sigterm" for s in L["stages"] if s["name"] not in ("'$victim'", "sim"))'
case $victim in
  phase1|estimator)
    check "actuation went to safe mode: summary safe_ticks > 0" 'S.get("safe_ticks", 0) > 0'
    check "the simulator ran all 3 s, on safe-mode commands after the kill (3000 ticks)" 'S.get("ticks", 0) >= 3000'
    check "actuation's own counters agree: safe > 0" 'counters("actuation").get("safe", 0) > 0'
    ;;
  phase2)
    check "actuation fell back to Phase I: summary fallback_ticks > 0" 'S.get("fallback_ticks", 0) > 0'
    check "the simulator ran all 3 s (3000 ticks)" 'S.get("ticks", 0) >= 3000'
    check "actuation's own counters: fallbacks > 0" 'counters("actuation").get("fallbacks", 0) > 0'
    ;;
  actuation)
    check "the simulator missed commands: missed_ticks > 0" 'S.get("missed_ticks", 0) > 0'
    # A tick missed before the kill means a stall of the host longer than the
    # set's 20 ms command timeout (seen once in a fresh-clone CI run,
    # 2026-12-25: tick 924 of 1515, with 5.8 ms state hops around it); at
    # most two such are not the kill's doing.
    check "the simulator got its commands until the kill: the misses are one run at the end (+ at most 2 host stalls)" \
      'S.get("commands_received", 0) > 100 and S.get("max_consecutive_missed", 0) >= 50 and S.get("missed_ticks") - S.get("max_consecutive_missed") <= 2'
    ;;
esac
it_finish
