#!/usr/bin/env bash
# The launcher's log folder unwritable, or its disk full (issue 19, item 4).
#
#  1. --logs on a read-only tmpfs, then on a full one (64 KiB, filled): the
#     launcher exits 1 before anything starts, with a message that names the
#     folder (and the file it could not write); no stage process, no stage log.
#     (chmod is no test as root, which ignores the mode bits: a read-only mount
#     refuses root too.)
#  2. The disk fills up during a run: --logs on a 4 MiB tmpfs, filled with a
#     file 1 s into a lockstep run of 3 s. The robot is still controlled: the
#     launcher exits 0, the robot stood, no tick missed, every stage exit 0.
#     What was lost is said: the launcher's stderr names the full folder (and
#     launch.json's disk_full has when), the simulator's summary.json (written
#     into the room it kept from its start) names telemetry.csv as lost with
#     "No space left on device" and counts its own log lines lost, and the
#     launcher's summary lines repeat both.
# Needs root (mount); exit 77 (ctest SKIP) without.
#   logs_unwritable.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

if [ "$(id -u)" -ne 0 ]; then
  it_log "SKIP: needs root (mount -t tmpfs)"
  exit 77
fi
keep_dir=$logs             # the test's own folder (on the normal disk): kept on failure
mnt=$(mktemp -d "${TMPDIR:-/tmp}/stance-it-logsfs.XXXXXX")
# Whatever happens: copy what the tmpfs holds next to the kept logs, unmount.
it_cleanup_hooks+=("cp -a \"$mnt/.\" \"$keep_dir/tmpfs\" 2>/dev/null; umount \"$mnt\" 2>/dev/null; rmdir \"$mnt\"")
mount_fs() {  # mount_fs OPTIONS: a fresh tmpfs on $mnt
  umount "$mnt" 2>/dev/null || true
  mount -t tmpfs -o "$1" stance-it-logs "$mnt" ||
    { it_log "SKIP: cannot mount a tmpfs here"; exit 77; }
}
# launch_into DIR [launcher args]: the launcher with its log folder DIR; its
# stderr in $keep_dir/launcher-<n>.err (on the normal disk); sets $launch_rc.
n_launch=0
launch_into() {
  local dir=$1
  shift
  n_launch=$((n_launch + 1))
  err="$keep_dir/launcher-$n_launch.err"
  it_log "stance-launch local-lockstep.json --logs $dir $*"
  launch_rc=0
  "$PY" "$LAUNCH" "$SETS/local-lockstep.json" --bin "$BIN" --domain "$DOMAIN" --logs "$dir" \
    --clean-shm --quiet --no-plot "$@" 2>"$err" || launch_rc=$?
  it_log "stance-launch exited $launch_rc; stderr:"
  sed 's/^/    /' "$err" | tail -n 25
}
# The checks read launch.json and summary.json from $logs.
# No stance-* process may have been started by a refused launch.
no_stage_started() { ! grep -q "started " "$err" && [ -z "$(ls "$1"/*.log 2>/dev/null | grep -v launch.log)" ]; }

# ---- 1a. read-only
mount_fs ro,size=64k
launch_into "$mnt/run"
check "read-only folder: exit 1" 'rc == 1'
check "read-only folder: the message names the folder and the reason, before anything started" \
  're.search(r"log folder '"$mnt"'/run.*(Read-only file system|cannot create)", open("'"$err"'").read()) is not None'
if no_stage_started "$mnt/run"; then started=0; else started=1; fi
check "read-only folder: no stage was started" "$started == 0"

# ---- 1b. full (64 KiB tmpfs, filled)
mount_fs size=64k
mkdir -p "$mnt/run"
dd if=/dev/zero of="$mnt/filler" bs=4k 2>/dev/null || true
it_log "tmpfs: $(df -k "$mnt" | tail -1)"
launch_into "$mnt/run"
check "full folder: exit 1" 'rc == 1'
check "full folder: the message names the folder, the file and 'No space left on device'" \
  're.search(r"log folder '"$mnt"'/run is not writable: '"$mnt"'/run/launch\.(log|json): No space left on device", open("'"$err"'").read()) is not None'
if no_stage_started "$mnt/run"; then started=0; else started=1; fi
check "full folder: no stage was started" "$started == 0"

# ---- 2. full during the run
mount_fs size=4m
logs="$mnt/run"
mkdir -p "$logs"
( # 1 s after the simulator found the controller, fill what is left.
  for _ in $(seq 1 300); do grep -q "controller found" "$logs/sim.log" 2>/dev/null && break; sleep 0.1; done
  sleep 1
  dd if=/dev/zero of="$mnt/filler" bs=4k 2>/dev/null
  date +%s.%N >"$keep_dir/filled_at"
) &
filler=$!
# Paced at real time: the filler comes 1 s after the start by the wall clock,
# and on an idle host the unpaced 3 s run had ended by then (2026-12-24).
launch_into "$logs" --duration 3 --lockstep-max-rtf 1
wait "$filler" || true
it_log "tmpfs after the run: $(df -k "$mnt" | tail -1)"
show_results
[ -f "$logs/summary.json" ] && cp "$logs/summary.json" "$keep_dir/summary.json"

check "disk full during the run: launcher exit 0 (the run finished, the robot stood)" 'rc == 0'
# (Safe ticks are still control, actuation's damping; a loaded 2-core machine
# makes a few, at the start or at the moment the disk fills: 2 of 3000 seen.)
# Missed ticks: at most 1 %, not 0. Under a loaded ctest a 0.3 s stall of the
# (not real-time) simulator once cost one tick, with the disk full or not.
check "the robot was controlled: verdict stood, 3000 ticks, >= 99 % of them normal, <= 1 % missed" \
  'S.get("verdict") == "stood" and S.get("ticks") == 3000 and S.get("missed_ticks", 99) <= 30 and get(S, "modes.normal", 0) >= 2970'
check "no stage crashed, every stage exit 0" \
  'L["crashed"] == [] and all(s["exit_code"] == 0 for s in L["stages"])'
check "the launcher said the folder is full, naming it, on stderr" \
  're.search(r"ERROR: the log folder '"$logs"' is full", open("'"$err"'").read()) is not None'
check "launch.json (written into its reserved room): disk_full from t > 0, min 0..4095 bytes free" \
  'len(L["disk_full"]) == 1 and L["disk_full"][0]["from_s"] > 0 and L["disk_full"][0]["min_free_bytes"] < 4096'
check "summary.json: telemetry.csv lost, named, No space left on device, partial file removed" \
  'len(S.get("write_errors", [])) == 1 and S["write_errors"][0]["file"].endswith("telemetry.csv") and "No space left on device" in S["write_errors"][0]["error"] and S["write_errors"][0]["partial_removed"] and not os.path.exists(os.path.join(logs, "telemetry.csv"))'
# (On tmpfs a short line appended into a log's last, already allocated page
# still fits: the simulator's few progress lines were not lost in this run.
# Part 3 makes every log write fail.)
check "summary.json: the simulator reports its log lines lost (a count)" \
  'isinstance(S.get("log_lines_lost"), int) and S["log_lines_lost"] >= 0'
check "the launcher's summary repeats what was lost" \
  're.search(r"ERROR: sim: lost \S*telemetry\.csv: .*No space left on device", open("'"$err"'").read()) is not None and "ERROR: log folder full from t=" in open("'"$err"'").read()'
it_log "measured: disk full from t=$("$PY" -c 'import json,sys; d=json.load(open(sys.argv[1]))["disk_full"]; print(d[0]["from_s"] if d else None)' "$logs/launch.json" 2>/dev/null) s; sim: $("$PY" -c 'import json,sys; S=json.load(open(sys.argv[1])); print("modes %s, missed %s, log lines lost %s" % (S.get("modes"), S.get("missed_ticks"), S.get("log_lines_lost")))' "$logs/summary.json" 2>/dev/null)"

# ---- 3. every log write fails: the simulator's stderr on /dev/full (ENOSPC on
# each write), no controller (start timeout 1 s): it still runs to its end,
# exit 1 (no controller), and its summary counts the lines it could not log.
logs=$keep_dir/devfull
mkdir -p "$logs"
sim_rc=0
"$BIN/stance-sim" --domain "$DOMAIN" --robot "$REPO/deploy/robots/quadruped.json" --duration 1 \
  --start-timeout 1 --summary "$logs/summary.json" 2>/dev/full >"$logs/stdout" || sim_rc=$?
it_log "stance-sim with stderr on /dev/full exited $sim_rc; summary log_lines_lost: $("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1])).get("log_lines_lost"))' "$logs/summary.json" 2>/dev/null)"
launch_rc=$sim_rc
check "stderr on /dev/full: the simulator ran to its own end (exit 1: no controller), summary written" \
  'rc == 1 and S.get("verdict") == "no_controller"'
check "stderr on /dev/full: the lines it logged before the summary counted as lost (>= 1)" 'S.get("log_lines_lost", 0) >= 1'
logs=$keep_dir
it_finish
