#!/usr/bin/env bash
# A participant without credentials on the secured set's domain
# (stance-intruder: it answers every robot state it reads with a joint command
# of ±20 N·m at ownership strength 10⁶, and writes 1000 blind commands a
# second besides) for 10 s: it discovers none of the stages' topics, reads no
# state, is matched by no reader, and the simulator takes none of its commands
# (every command from actuation's instance 10, no instance switch, none
# rejected or stale). First the same intruder against the plain set, briefly:
# there it does take the motors over (so this test can fail).
#   security_intruder.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"
[ -x "$BIN/stance-intruder" ] || { it_log "FAIL: $BIN/stance-intruder not built"; exit 1; }

# 1. The plain set: the intruder owns stance/joint_command within a tick.
start_set "$SETS/local-lockstep.json" --duration 4
timeout 30 "$BIN/stance-intruder" --domain "$DOMAIN" --seconds 3 >"$logs/intruder-plain.json" 2>"$logs/intruder-plain.err" || true
finish_set
mkdir -p "$logs/plain"
cp "$logs/summary.json" "$logs/launch.json" "$logs/plain/" 2>/dev/null || true
it_log "plain set: $(cat "$logs/intruder-plain.json")"
P='json.load(open(os.path.join(logs, "plain", "summary.json")))'
I='json.load(open(os.path.join(logs, "intruder-plain.json")))'
check "plain set: the intruder found the topics, read states, its commands were matched" \
  "$I"'["endpoints_discovered"] > 5 and '"$I"'["states_read"] > 0 and '"$I"'["command_readers_matched_max"] >= 1'
check "plain set: the simulator applied the intruder's commands (instance 1000000)" \
  "get($P, 'instances.actuation', {}).get('1000000', 0) > 0"

# 2. The secured set, 10 s of trying.
rm -f "$logs/summary.json" "$logs/launch.json" "$logs"/*.log  # start_set waits for a new sim.log
start_set "$SETS/local-secure.json" --duration 14
timeout 30 "$BIN/stance-intruder" --domain "$DOMAIN" --seconds 10 >"$logs/intruder.json" 2>"$logs/intruder.err" || true
alive=$(set_alive)
finish_set
show_results
it_log "secure set: $(cat "$logs/intruder.json")"
J='json.load(open(os.path.join(logs, "intruder.json")))'
check "the set was still running when the intruder stopped" "$alive == 1"
check "the intruder tried for >= 10 s, > 5000 blind commands written" \
  "$J"'["seconds"] >= 10 and '"$J"'["commands_blind"] > 5000'
check "the intruder discovered no writer and no reader (0 topics)" \
  "$J"'["endpoints_discovered"] == 0 and '"$J"'["writers_discovered"] == {} and '"$J"'["readers_discovered"] == {}'
check "the intruder read no robot state; its writer was matched by no reader" \
  "$J"'["states_read"] == 0 and '"$J"'["state_writers_matched"] == 0 and '"$J"'["command_readers_matched_max"] == 0'
check "launcher exit 0, verdict stood, 14000 ticks, 0 missed" \
  'rc == 0 and S.get("verdict") == "stood" and S.get("ticks") == 14000 and S.get("missed_ticks") == 0'
check "every applied command came from actuation instance 10; no instance switch" \
  'get(S, "instances.actuation") == {"10": 14000} and S.get("instance_switch_count") == 0'
# Duplicates: actuation answers state 0 again when the simulator re-sends it
# at start-up before command 0 arrived (a slow secured start); at most 2.
check "the simulator received only actuation's commands (none rejected or stale; duplicates only start-up answers)" \
  'S.get("commands_received") == 14000 + S.get("duplicate_commands", 99) + S.get("startup_safe_commands", 99) and S.get("rejected_commands") == 0 and S.get("stale_commands") == 0 and S.get("duplicate_commands", 99) <= 2'
check "no safe or fallback ticks" 'S.get("safe_ticks") == 0 and S.get("fallback_ticks") == 0'
it_finish
