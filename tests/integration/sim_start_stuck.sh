#!/usr/bin/env bash
# A simulator that can neither start nor give up (issue 19): stance-sim ends
# a start-up without a controller itself, at its start timeout; one that is
# starved (a Fast DDS thread of the composed controller spun on both cores at
# SCHED_FIFO 50 for 22 minutes so, 2026-12-24) stays alive and the set would
# never end. Here stance-sim is a stand-in that logs its first line and then
# sleeps; the set's start timeout is 2 s. The launcher must stop the set
# itself 30 s after that timeout (SIM_START_GRACE_S), exit 1, and say why,
# naming the simulator and its start timeout; every real stage stops cleanly.
#   sim_start_stuck.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_name="sim_start_stuck"
it_init "$@"

stand_in stance-sim <<'SIM'
#!/usr/bin/env bash
echo "$(date +%H:%M:%S.%N) sim INFO stand-in: never finds the controller, never gives up"
exec sleep 3600
SIM
"$PY" - "$SETS/local-lockstep.json" "$logs/stuck.json" <<'PYEOF'
import json, os, sys
s = json.load(open(sys.argv[1]))
s["robot"] = os.path.join(os.path.dirname(sys.argv[1]), s["robot"])
s["start_timeout"] = 2
json.dump(s, open(sys.argv[2], "w"))
PYEOF

t0=$(date +%s)
run_set "$logs/stuck.json" --duration 3 2> "$logs/launcher.err"
took=$(( $(date +%s) - t0 ))
it_log "launcher stderr, last lines:"; tail -5 "$logs/launcher.err" | sed 's/^/    /'

check "launcher exit 1: the set failed" 'rc == 1'
check "it stopped the set itself, 30 s after the 2 s start timeout, and said why" \
  '"sim neither found the controller nor gave up within its start timeout (2 s) + 30 s" in L["stop_reason"]'
check "the message is on the launcher's stderr" \
  '"neither found the controller nor gave up" in open(logs + "/launcher.err").read()'
check "it took about 32 s, not the stand-in's hour (${took} s)" "25 <= $took <= 90"
check "before stopping, it wrote every live stage's threads with class and priority (ps -L)" \
  'all(any(l.split()[0] == n and l.split()[4] in ("TS", "FF", "RR", "B", "IDL") for l in open(logs + "/threads-start-stuck.txt").read().splitlines()[1:]) for n in ("sim", "estimator", "phase1", "phase2", "actuation"))'
check "every controller stage stopped cleanly" \
  'all(stage(n)["exit_code"] == 0 for n in ("estimator", "phase1", "phase2", "actuation"))'
it_finish
