#!/usr/bin/env bash
# The composed set (issue 21; deploy/sets/local-composed.json): the four
# controller stages in one stance-controller process, the simulator in
# another, lockstep, 20 s: the robot stands with 0 missed ticks; stance-spy
# sees each composed stage as its own participant on the usual topics; and a
# stance-phase1 of its own process with a higher strength, started mid-run
# (a composed stage swapped out into its own process), takes Phase I over
# with no missed tick. The stages hand their outputs to each other
# in-process (bus/handoff.hpp): the controller's log names each link, and the
# stages' inputs counted what they were handed; and one DDS reader per topic
# takes the process's samples from the other processes (Reader::Feed).
#   composed_set.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

# Long enough in simulated time that the run outlasts the join on an idle
# host too (lockstep runs at 2.5x real time there: 6 s ended before a
# phase1 started after the spy had joined).
start_set "$SETS/local-composed.json" --duration 20
"$BIN/stance-phase1" --domain "$DOMAIN" --strength 20 --name phase1-own >"$logs/phase1-own.log" 2>&1 &
own=$!
it_cleanup_hooks+=("kill $own 2>/dev/null")
timeout 20 "$BIN/stance-spy" --domain "$DOMAIN" topics --seconds 2 >"$logs/topics.json" 2>"$logs/topics.err" || true
finish_set
kill -TERM "$own" 2>/dev/null; wait "$own" 2>/dev/null || true
show_results
check "launcher exit 0, verdict stood, 20000 ticks, 0 missed" \
  'rc == 0 and S.get("verdict") == "stood" and S.get("ticks") == 20000 and S.get("missed_ticks") == 0'
check "one controller process ran the four stages (its ready line names them)" \
  '"estimator, phase1, phase2, actuation in one process" in log("controller") and [s["name"] for s in L["stages"]] == ["controller", "sim"]'
check "each output is handed over in-process to the stages beside it" \
  'all(l in log("controller") for l in ("stance/contact_problem: handed over in-process to phase2, phase1", "stance/phase1_solution: handed over in-process to actuation, phase2", "stance/phase2_solution: handed over in-process to actuation", "hand-off in-process"))'
check "one DDS reader per topic in the process: a later input takes the samples from the first" \
  'all(l in log("controller") for l in ("stance/robot_state: estimator takes it from actuation\x27s reader in-process", "stance/phase1_solution: phase2 takes it from actuation\x27s reader in-process", "stance/contact_problem: phase1 takes it from phase2\x27s reader in-process"))'
check "actuation took its solutions in-process (its exit line counts them)" \
  're.search(r"phase1 (\d+)/\d+ \((\d+) in-process\), phase2 (\d+)/\d+ \((\d+) in-process\)", log("controller")) is not None'
T='json.load(open(os.path.join(logs, "topics.json")))'
check "stance-spy saw each composed stage as a participant of its own" \
  'all(any(p.get("participant", "") == "stance/controller/" + k for p in '"$T"'["participants"]) for k in ("estimator", "phase1", "phase2", "actuation"))'
check "the own-process phase1 (strength 20) took Phase I over; every tick answered" \
  'get(S, "instances.phase1", {}).get("20", 0) > 1000 and S.get("missed_ticks") == 0 and S.get("safe_ticks") == 0'

# The same set with Fast DDS's own delivery between the stages
# (stance-controller --handoff dds, as deploy/bench-set measures it): no
# link made, the robot stands, every tick answered.
first_logs=$logs
logs="$first_logs/handoff-dds"
mkdir -p "$logs"
"$PY" - "$SETS/local-composed.json" "$logs/dds.json" <<'PYEOF'
import json, os, sys
s = json.load(open(sys.argv[1]))
s["robot"] = os.path.join(os.path.dirname(sys.argv[1]), s["robot"])
for st in s["stages"]:
    if st["name"] == "controller":
        st["args"] = st.get("args", []) + ["--handoff", "dds"]
json.dump(s, open(sys.argv[2], "w"))
PYEOF
run_set "$logs/dds.json" --duration 4
show_results
check "--handoff dds: launcher exit 0, verdict stood, 4000 ticks, 0 missed" \
  'rc == 0 and S.get("verdict") == "stood" and S.get("ticks") == 4000 and S.get("missed_ticks") == 0'
check "--handoff dds: its ready line says so; no output linked, no reader fed in-process" \
  '"hand-off dds" in log("controller") and "handed over in-process" not in log("controller") and "reader in-process" not in log("controller")'
logs=$first_logs
it_finish
