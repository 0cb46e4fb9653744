#!/usr/bin/env bash
# The secured set (deploy/sets/local-secure.json: the lockstep set with DDS
# Security; docs/security.md) stands as the plain one does: the launcher made
# the credentials in the log folder, every stage joined with its own identity,
# the robot stood, no tick was missed, every controller stage served.
#   security_set_stands.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

run_set "$SETS/local-secure.json" --duration 6
show_results

check "launcher exit 0, nothing crashed" 'rc == 0 and L["exit_code"] == 0 and L["crashed"] == []'
check "every stage ran and stopped cleanly (exit 0)" \
  'len(L["stages"]) == 5 and all(s["exit_code"] == 0 and not s["crashed"] for s in L["stages"])'
check "the credentials were made in the log folder and pass stance-security check" \
  'L["run"]["security"] == os.path.join(logs, "security") and os.path.isfile(os.path.join(logs, "security", "governance.p7s")) and "made now" in open(os.path.join(logs, "launch.log")).read()'
"$REPO/deploy/stance-security" check "$logs/security" >"$logs/check.out" 2>&1 || true
check "stance-security check DIR: ok" '"ok" in open(os.path.join(logs, "check.out")).read()'
for st in sim estimator phase1 phase2 actuation; do
  check "$st joined with --security DIR --identity $st" \
    '(lambda c: c[c.index("--security") + 1] == L["run"]["security"] and c[c.index("--identity") + 1] == "'$st'")(stage("'$st'")["command"])'
done
check "the launcher saw the controllers authenticate each other, then reported the simulator's pairs" \
  '"the 4 controller stages authenticated each other" in open(os.path.join(logs, "launch.log")).read() and ("sim and the controller stages authenticated each other" in open(os.path.join(logs, "launch.log")).read() or "after the simulator'"'"'s start, not authenticated yet: " in open(os.path.join(logs, "launch.log")).read())'
# The pairs data flows between (deploy/stance-security, publishes/subscribes).
# Fast DDS has left sim and phase1, which share no topic, unauthenticated for a
# whole run under load; the launcher says so (docs/security.md), and only the
# pairs that exchange samples must have authenticated here.
declare -A PEERS=([sim]="estimator actuation" [estimator]="sim phase1 phase2"
                  [phase1]="estimator phase2 actuation" [phase2]="estimator phase1 actuation"
                  [actuation]="sim phase1 phase2")
for st in sim estimator phase1 phase2 actuation; do
  check "$st logged the stages it exchanges samples with (${PEERS[$st]}) authenticated and authorized" \
    'set("stance/" + p for p in "'"${PEERS[$st]}"'".split()) <= set(re.findall(r"DDS Security: (stance/\S+) \(\w+\) authenticated and authorized", log("'$st'")))'
done
check "summary: verdict stood" 'S.get("verdict") == "stood"'
check "summary: 6000 ticks, missed_ticks 0, no late commands" \
  'S.get("ticks") == 6000 and S.get("missed_ticks") == 0 and S.get("late_commands") == 0'
check "summary: no solver failures, no safe or fallback ticks" \
  'S.get("solver_failures") == 0 and S.get("safe_ticks") == 0 and S.get("fallback_ticks") == 0'
check "summary: every command from actuation instance 10, no instance switch" \
  'get(S, "instances.actuation") == {"10": 6000} and S.get("instance_switch_count") == 0'
check "summary: state_to_command latency measured" \
  'get(S, "latency.state_to_command.count", 0) > 5000 and get(S, "latency.state_to_command.median_us", 0) > 0'
for st in estimator phase1 phase2 actuation; do
  check "$st served (its 'serving' line) and wrote 6000 outputs" \
    '"INFO serving:" in log("'$st'") and counters("'$st'").get("outputs", 0) >= 6000'
done
it_finish
