#!/usr/bin/env bash
# The simulator restarted mid-run (issue 19, item 4): stance-launch
# --restart sim@1.5 SIGKILLs stance-sim 1.5 s into a lockstep run of
# deploy/sets/local-lockstep.json and starts a new one (same flags, same
# domain) while the four controller stages run on. The new simulator starts
# again at tick 0; each stage's bus::TickGate refuses its ticks as stale (the
# last ones taken were ~1000 higher) until 25 inputs in a row form a steady
# sequence, then follows it. Asserted:
#   - the controller stages were never restarted: one process each for the
#     whole run (one launch.json record each, started before the kill, one
#     "ready" line in its log), stopped cleanly by the final SIGTERM;
#   - each of them resynchronized (its exit counters: resyncs >= 1, its log:
#     "following a new tick sequence");
#   - the new simulator's run (summary.json) stood, all its ticks had a
#     command (missed_ticks 0), and normal commands (mode 0) came back within
#     RESYNC_MAX ticks and then never left;
#   - the launcher exits 0 (a restart is not a crash).
# The numbers (startup of the new sim, the first normal tick, safe and
# fallback ticks) are printed for docs/robustness.md.
#   sim_restart.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

RESYNC_MAX=200
run_set "$SETS/local-lockstep.json" --timing lockstep --duration 3 --motion sway --restart sim@1.5
show_results

check "launcher exit 0 (the restart is not a crash; the new run stood)" 'rc == 0 and L["crashed"] == []'
check "launch.json: one restart, delivered; the old sim killed by it, a new one started and ready" \
  'len(L["restarts"]) == 1 and L["restarts"][0]["delivered"] and L["restarts"][0]["status"] == "started" and stage("sim")["stopped_by"] == "restart-option" and stage("sim")["signal"] == 9 and L["restarts"][0]["new_name"] == "sim-restart1" and stage("sim-restart1")["ready_s"] is not None and stage("sim-restart1")["pid"] != stage("sim")["pid"]'
check "the restart happened 1.5 s into the first run" \
  '1.45 <= L["restarts"][0]["killed_t"] - L["kill_clock_s"] <= 2.0'
for st in estimator phase1 phase2 actuation; do
  check "$st: one process for the whole run (started before the kill, stopped by the final SIGTERM, exit 0)" \
    'len([s for s in L["stages"] if s["kind"] == "'$st'"]) == 1 and stage("'$st'")["start_s"] < L["restarts"][0]["killed_t"] and stage("'$st'")["stopped_by"] == "sigterm" and stage("'$st'")["exit_code"] == 0'
  check "$st: its log is that one process's (no second start line), and it resynchronized (resyncs >= 1)" \
    'log("'$st'").count("INFO ready") == 1 and counters("'$st'").get("resyncs", 0) >= 1 and "following a new tick sequence" in log("'$st'")'
done
check "the new simulator's run: stood, 3000 ticks, none missed" \
  'S.get("verdict") == "stood" and S.get("ticks") == 3000 and S.get("missed_ticks") == 0'
check "normal commands within '$RESYNC_MAX' ticks of the new tick 0, and only normal ones after" \
  'first_normal() is not None and first_normal() <= '$RESYNC_MAX' and all(int(r["mode"]) == 0 for r in rows()[first_normal():])'

# The numbers, from the new sim's telemetry and the stages' logs.
"$PY" - "$logs" <<'EOF'
import csv, json, os, re, sys
logs = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(logs, "telemetry.csv"))))
first = next((i for i, r in enumerate(rows) if int(r["mode"]) == 0), None)
S = json.load(open(os.path.join(logs, "summary.json")))
L = json.load(open(os.path.join(logs, "launch.json")))
r = L["restarts"][0]
res = {}
for st in ("estimator", "phase1", "phase2", "actuation"):
    text = open(os.path.join(logs, st + ".log"), errors="replace").read()
    m = re.findall(r"following a new tick sequence from tick (\d+)", text)
    res[st] = [int(x) for x in m]
print("[sim_restart] measured: new sim started %.2f s after the kill, its controller found after "
      "%.3f s; first normal command at new tick %s; safe ticks %s, fallback ticks %s of %s; "
      "each stage followed the new sequence from tick %s" % (
          r["started_t"] - r["killed_t"], S.get("startup_s", float("nan")), first,
          S.get("safe_ticks"), S.get("fallback_ticks"), S.get("ticks"), res))
EOF
it_finish
