#!/usr/bin/env bash
# Stale motion commands time out to a stop (issue 16). The lockstep set of
# drive_trot.sh runs 14 simulated s (lockstep runs at 1.3-1.8x real time here:
# with 10 s, the robot was still slowing down in the last second when the
# kill came late). A first stance-drive (trot, 0.3 m/s)
# runs 1.5 s and exits cleanly: its stop (gait stand) reaches the estimator,
# which therefore has nothing to time out. A second one drives for 2 s and
# is SIGKILLed (no stop sent): the estimator logs the timeout once, stops the
# walk, and the robot stands still for the rest of the run (forward speed
# over the last simulated second near zero) after having walked.
#   drive_timeout.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"
DRIVE="$BIN/stance-drive"
[ -x "$DRIVE" ] || { it_log "FAIL: $DRIVE not built"; exit 1; }

start_set "$IT_DIR/drive-lockstep.json" --duration 14
first_rc=0
"$DRIVE" --domain "$DOMAIN" --gait trot --speed 0.3 --duration 1.5 >"$logs/drive-first.out" \
  2>"$logs/drive-first.log" || first_rc=$?
sleep 1
"$DRIVE" --domain "$DOMAIN" --gait trot --speed 0.3 >"$logs/drive-killed.out" 2>"$logs/drive-killed.log" &
drive_pid=$!
it_cleanup_hooks+=("kill -KILL $drive_pid 2>/dev/null")
sleep 2
alive_at_kill=$(set_alive)
kill -KILL "$drive_pid"
killed_rc=0
wait "$drive_pid" 2>/dev/null || killed_rc=$?
finish_set
show_results

check "the set stood (launcher exit 0), and was running when the driver was killed" \
  'rc == 0 and S.get("verdict") == "stood" and '"$alive_at_kill"' == 1'
check "first driver: exit 0, its stop acknowledged" \
  "$first_rc"' == 0 and "acknowledged" in open(os.path.join(logs, "drive-first.out")).read()'
check "estimator: the first driver's stop taken (a stand command)" \
  're.search(r"motion command \d+: stand, forward 0\.000 m/s", log("estimator"))'
check "second driver killed by SIGKILL (exit 137), having sent no stop" \
  "$killed_rc"' == 137 and "stop sent" not in open(os.path.join(logs, "drive-killed.out")).read()'
check "estimator: exactly one timeout logged, and counted" \
  'len(re.findall(r"WARN motion command timed out", log("estimator"))) == 1 and re.search(r"INFO motion commands taken \d+, rejected 0, ignored 0, timeouts 1", log("estimator"))'
check "the robot walked before (more than 0.2 m forward)" \
  'get(S, "base_end_p_W_m", [0])[0] - get(S, "base_start_p_W_m", [0])[0] > 0.2'
check "and stopped: forward speed over the last second under 0.01 m/s" \
  'abs(get(S, "base_velocity_last_s_m_s", [1])[0]) < 0.01'
it_finish
