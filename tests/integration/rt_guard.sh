#!/usr/bin/env bash
# The kernel's guard on a real-time stage (issue 21): a thread that runs under
# SCHED_FIFO without ever blocking starves every thread below it on its CPUs,
# the launcher's and the shell's included (a Fast DDS thread of the composed
# controller did so for 68 minutes, 2026-12-24). The launcher gives each stage
# with an rt_priority an RLIMIT_RTTIME of the set's rt_guard_s, so the kernel
# stops such a stage (SIGXCPU) however busy the machine is. Here the
# controller is a stand-in that logs its ready line and then spins at
# SCHED_FIFO 50 on CPU 1 with rt_guard_s 0.5: the launcher must report it
# killed by SIGXCPU within seconds, name the guard, stop the set and exit
# non-zero. Needs root (SCHED_FIFO); skipped (77) without.
#   rt_guard.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_name="rt_guard"
it_init "$@"
if [ "$(id -u)" -ne 0 ]; then
  it_log "SKIP: needs root (SCHED_FIFO)"
  exit 77
fi

stand_in stance-controller <<'CONTROLLER'
#!/usr/bin/env bash
echo "$(date +%H:%M:%S.%N) controller INFO ready: stand-in that spins without blocking"
grep -i "realtime timeout" /proc/$$/limits
while :; do :; done
CONTROLLER
"$PY" - "$SETS/local-composed-realtime.json" "$logs/spin.json" <<'PYEOF'
import json, os, sys
s = json.load(open(sys.argv[1]))
s["robot"] = os.path.join(os.path.dirname(sys.argv[1]), s["robot"])
s["rt_guard_s"] = 0.5
s["on_stage_exit"] = "stop"
cpus = os.sched_getaffinity(0)
for st in s["stages"]:  # CPU 1 as the set has it, else the last one this test may use
    st["cpus"] = [1] if 1 in cpus else [max(cpus)]
json.dump(s, open(sys.argv[2], "w"))
PYEOF

t0=$(date +%s.%N)
run_set "$logs/spin.json" --duration 20 2> "$logs/launcher.err"
took=$("$PY" -c "import sys; print('%.1f' % ($(date +%s.%N) - $t0))")
it_log "launcher stderr, last lines:"; tail -5 "$logs/launcher.err" | sed 's/^/    /'
rttime=$(grep -i "realtime timeout" "$logs/controller.log" | awk '{print $4 ":" $5}')
it_log "the stand-in's RLIMIT_RTTIME (soft:hard, µs): ${rttime:-none}"

check "launcher exit non-zero: a stage died" 'rc != 0'
check "the kernel stopped the spinning controller with SIGXCPU" \
  'stage("controller")["signal_name"] == "SIGXCPU"'
check "its reason names the guard and the priority" \
  '"without blocking" in stage("controller")["reason"] and "rt_guard_s" in stage("controller")["reason"] and "SCHED_FIFO 50" in stage("controller")["reason"]'
check "the launcher said so on its stderr" \
  '"rt_guard_s, RLIMIT_RTTIME" in open(logs + "/launcher.err").read()'
check "it stopped the set, not the 20 s run nor a start timeout (${took} s)" "$took < 15"
check "it ran with RLIMIT_RTTIME 0.5 s soft, 1.5 s hard (${rttime:-none})" "'$rttime' == '500000:1500000'"
check "the controller ran at least the guard's 0.5 s first" \
  'stage("controller")["stop_s"] - stage("controller")["start_s"] >= 0.45'
it_finish
