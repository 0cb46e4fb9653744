#!/usr/bin/env bash
# Hostile samples on one control topic (issue 18, item 3). The lockstep set
# stands 8 simulated s; after the chain runs, stance-inject (a rogue writer
# at ownership strength 10⁶, which owns the topic while it writes) publishes
# KINDS on TOPIC for 1 s, one a tick, cycled. Then it stops. No stage may
# crash or publish a non-finite torque; actuation is in safe mode (or falls
# back) while the rogue owns the topic, never leaving the simulator without
# a command for more than 5 ticks in a row, and normal again after it; the
# stage that reads the topic counts what it refused, by reason; the robot
# stands (on a solution topic: does not fall, see below).
#   hostile_sample.sh TOPIC KIND[,KIND...] --bin BUILD/bin [--domain OFFSET] [--keep]
TOPIC=$1
KINDS=$2
shift 2
source "$(dirname "$0")/lib.sh"
it_name="hostile_${TOPIC}"
it_init "$@"
INJECT="$BIN/stance-inject"
[ -x "$INJECT" ] || { it_log "FAIL: $INJECT not built"; exit 1; }

# Paced at real time (start_set), so that the rogue's second lasts a
# simulated second. On robot_state the rogue writes state k as soon as
# command k-1 comes, ahead of the simulator's own, which the exclusive
# ownership then hides: its refused ticks stalled the chain (20 ticks without
# a command, a gap of 1 s) until actuation answered a state refused by its
# tick with a safe command at the deadline and the simulator kept an early
# command for the next tick (docs/robustness.md, "Hostile samples on the bus").
start_set "$SETS/local-lockstep.json" --duration 8 --motion stand
sleep 1
inject_rc=0
# shellcheck disable=SC2046
"$INJECT" --domain "$DOMAIN" --topic "$TOPIC" --seconds 1 $(printf -- '--kind %s ' ${KINDS//,/ }) \
  >"$logs/inject.out" 2>"$logs/inject.log" || inject_rc=$?
alive_after=$(set_alive)
finish_set
show_results
it_log "inject: $(cat "$logs/inject.out")"

check "stance-inject exit 0, samples written" \
  "$inject_rc"' == 0 and sum(json.load(open(os.path.join(logs, "inject.out")))["written"].values()) > 0'
check "the set was still running after the attack" "$alive_after"' == 1'
case "$TOPIC" in
  phase1_solution|phase2_solution)
    # A solution's torques within the effort limits are applied, and beyond
    # them clamped, by design: the rogue's 10⁶ N·m (clamped) and replayed old
    # solutions move the robot, 1-5 degrees of tilt (docs/robustness.md). Only
    # DDS Security keeps such a writer out. It must not fall.
    check "nothing crashed, the robot did not fall (stood, or out of the stand bounds but up)" \
      'rc in (0, 4) and L["crashed"] == [] and S.get("verdict") in ("stood", "out_of_bounds") and S.get("base_height_error_m", 1) < 0.05 and S.get("tilt_deg", 90) < 20' ;;
  *)
    check "launcher exit 0: nothing crashed, the robot stood" 'rc == 0 and L["crashed"] == [] and S.get("verdict") == "stood"' ;;
esac
check "every applied torque finite" \
  'all(all(math.isfinite(float(v)) for k, v in r.items() if k.startswith("tau_")) for r in csv.DictReader(open(os.path.join(logs, "telemetry.csv"))))'
if [ "$TOPIC" != joint_command ]; then  # a rogue command never reaches actuation
  check "actuation left normal mode during the attack (safe or fallback ticks)" \
    'S.get("modes", {}).get("safe", 0) + S.get("modes", {}).get("fallback", 0) > 0'
  # A refused input ends in a safe command at actuation's deadline (30 ms),
  # before the simulator's timeout (50 ms): the chain does not stall. On
  # robot_state it had, 20 ticks in a row (a gap of 1 s). The rogue's own
  # commands (joint_command) hide actuation's, and each one the simulator
  # refuses is a missed tick, by design.
  check "no stall: at most 5 ticks in a row without a command" \
    'S.get("max_consecutive_missed", 99) <= 5'
fi
case "$TOPIC" in
  robot_state) readers="estimator actuation" ;;
  contact_problem) readers="phase1 phase2" ;;
  phase1_solution) readers="phase2 actuation" ;;
  phase2_solution) readers="actuation" ;;
  joint_command) readers="" ;;
esac
if [ -n "$readers" ]; then
  check "the readers of $TOPIC ($readers) refused samples, counted by reason, stale or as tick jumps"     'sum(counters(s).get("rejected", 0) + counters(s).get("tick_jumps", 0) + counters(s).get("stale", 0) + counters(s).get("repeats", 0) for s in "'"$readers"'".split()) > 0'
else
  check "the simulator refused the hostile commands (rejected or stale)"     'S.get("rejected_commands", 0) + S.get("stale_commands", 0) > 0'
fi
check "normal again after it: the last 1000 commands in normal mode" \
  'all(int(r["mode"]) == 0 for r in list(csv.DictReader(open(os.path.join(logs, "telemetry.csv"))))[-1000:])'
it_finish
