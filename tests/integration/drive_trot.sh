#!/usr/bin/env bash
# stance-drive moves the robot (issue 16): the lockstep set runs the
# quadruped trotting in place (tests/integration/drive-lockstep.json,
# trot-in-place.json: motion trot at speed 0, 8 simulated s); from another
# process `stance-drive --gait trot --speed 0.3` sends velocity commands on
# stance/motion_command until the run is over. The robot must walk forward
# (without the driver it stays within about 3 mm of where it started) at
# the commanded speed over the last simulated second, and stand; the
# estimator took the commands, rejected none and never timed out; the
# driver exits 0 on SIGTERM, saying it sent its stop.
#   drive_trot.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"
DRIVE="$BIN/stance-drive"
[ -x "$DRIVE" ] || { it_log "FAIL: $DRIVE not built"; exit 1; }

start_set "$IT_DIR/drive-lockstep.json"
"$DRIVE" --domain "$DOMAIN" --gait trot --speed 0.3 >"$logs/drive.out" 2>"$logs/drive.log" &
drive_pid=$!
it_cleanup_hooks+=("kill -KILL $drive_pid 2>/dev/null")
finish_set
kill -TERM "$drive_pid" 2>/dev/null
drive_rc=0
wait "$drive_pid" || drive_rc=$?
show_results
it_log "drive.out: $(tail -n 3 "$logs/drive.out" | tr '\n' ' ')"

check "the set ran the trot and stood (launcher exit 0)" \
  'rc == 0 and S.get("verdict") == "stood" and S.get("motion") == "trot"'
check "the base walked forward more than 0.5 m" \
  'get(S, "base_end_p_W_m", [0])[0] - get(S, "base_start_p_W_m", [0])[0] > 0.5'
check "forward speed over the last second 0.3 m/s within 10 %" \
  'abs(get(S, "base_velocity_last_s_m_s", [0])[0] - 0.3) <= 0.03'
check "sideways drift under 5 cm" 'abs(get(S, "base_end_p_W_m", [0, 1])[1]) < 0.05'
check "estimator: a trot command at 0.300 m/s taken" \
  're.search(r"motion command \d+: trot, forward 0\.300 m/s", log("estimator"))'
check "estimator: more than 20 commands taken, none rejected, no timeout" \
  're.search(r"INFO motion commands taken (\d+), rejected 0, ignored 0, timeouts 0", log("estimator")) and int(re.search(r"INFO motion commands taken (\d+)", log("estimator")).group(1)) > 20'
check "drive: one reader matched, exit 0 on SIGTERM, stop sent" \
  "$drive_rc"' == 0 and "; 1 reader(s) matched" in open(os.path.join(logs, "drive.out")).read() and "stop sent" in open(os.path.join(logs, "drive.out")).read()'
it_finish
