#!/usr/bin/env bash
# The whole component set on this host (deploy/sets/local-lockstep.json:
# shared memory, lockstep, 10 s of sway): the launcher reports a clean run,
# the robot stands, every controller stage's latency is measured and the
# simulator never missed a command.
#   set_stands_lockstep.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

run_set "$SETS/local-lockstep.json" --timing lockstep --duration 10 --motion sway
show_results

check "launcher exit 0" 'rc == 0'
check "launch.json: exit_code 0, nothing crashed" 'L["exit_code"] == 0 and L["crashed"] == []'
check "every stage ran and stopped cleanly (exit 0)" \
  'len(L["stages"]) == 5 and all(s["exit_code"] == 0 and not s["crashed"] for s in L["stages"])'
check "the simulator ran lockstep, 10 s, sway, on our domain" \
  '"--timing" in stage("sim")["command"] and stage("sim")["command"][stage("sim")["command"].index("--timing") + 1] == "lockstep" and L["run"]["duration"] == 10 and L["run"]["motion"] == "sway" and L["run"]["domain"] == '"$DOMAIN"
check "summary: verdict stood" 'S.get("verdict") == "stood"'
check "summary: missed_ticks 0" 'S.get("missed_ticks") == 0'
check "summary: no solver failures" 'S.get("solver_failures") == 0'
check "summary: no safe-mode ticks" 'S.get("safe_ticks") == 0'
for st in estimator phase1 phase2 actuation; do
  check "summary: $st latency median_us > 0, p99_us >= median_us" \
    'get(S, "latency.'$st'.median_us", 0) > 0 and get(S, "latency.'$st'.p99_us", 0) >= get(S, "latency.'$st'.median_us", 0)'
done
check "summary: base height error and max dτ/dt reported" \
  'isinstance(S.get("base_height_error_m"), (int, float)) and isinstance(S.get("max_dtau_dt_Nm_per_s"), (int, float))'
for st in estimator phase1 phase2 actuation; do
  check "$st.log ends with its counters, outputs > 0" 'counters("'$st'").get("outputs", 0) > 0'
done
check "telemetry.csv written, > 100 lines" \
  'os.path.isfile(os.path.join(logs, "telemetry.csv")) and sum(1 for _ in open(os.path.join(logs, "telemetry.csv"))) > 100'
it_finish
