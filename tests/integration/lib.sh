# Shared by the launched multi-process tests (sourced, not run).
#
#   source lib.sh; it_init "$@"        # --bin DIR [--domain N] [--keep]
#   run_set CONFIG [launcher args...]  # runs deploy/stance-launch; sets $launch_rc
#   start_set CONFIG [args...]; ...; finish_set   # the same, acting on the running set
#   check "what" 'python expression'   # L: launch.json, S: summary.json, logs: log folder
#   it_finish                          # exit 0 when every check passed, else 1
#
# Each test gets its own DDS domain (ids from 40 up, shifted by
# $STANCE_TEST_DOMAIN_BASE - 40 when that is set, so two checkouts can test on
# one machine), a temporary log folder (kept, and its path printed, when a
# check fails or with --keep / STANCE_TEST_KEEP_LOGS=1), and Fast DDS leftovers
# in /dev/shm removed before and after, unless another process still uses them.
set -u

IT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$IT_DIR/../.." && pwd)
LAUNCH="$REPO/deploy/stance-launch"
# The system python3 when there is one (a pyenv shim costs ~0.6 s a start).
PY=$( [ -x /usr/bin/python3 ] && echo /usr/bin/python3 || command -v python3 )
SETS="$REPO/deploy/sets"
it_name=$(basename "$0" .sh)
it_failures=0
it_checks=0
launch_rc=""

it_log() { echo "[$it_name] $*"; }

# Removes Fast DDS shared-memory files that no process uses (a DDS
# participant of another run on this machine keeps its own).
clean_shm() { it_log "$("$REPO/deploy/clean-shm.sh")"; }

# stand_in PROGRAM < SCRIPT: $logs/bin holds every stance-* program of $BIN
# (links) but PROGRAM, which is SCRIPT (stdin); BIN points there from now on.
stand_in() {
  local dir="$logs/bin" prog
  mkdir -p "$dir"
  for prog in "$BIN"/stance-*; do ln -sf "$prog" "$dir/$(basename "$prog")"; done
  rm -f "$dir/$1"
  cat > "$dir/$1"
  chmod +x "$dir/$1"
  BIN=$dir
}

it_cleanup_hooks=()
it_on_exit() {
  local rc=$?
  local h
  # A failed check fails the test even when the script forgot it_finish
  # (hostile_sample.sh did, and passed with a failed check).
  if [ "$rc" -eq 0 ] && [ "${it_failures:-0}" -ne 0 ]; then
    it_log "FAILED: $it_failures of $it_checks checks (the script exited 0 without it_finish)"
    rc=1
  fi
  for h in "${it_cleanup_hooks[@]+"${it_cleanup_hooks[@]}"}"; do eval "$h" || true; done
  clean_shm
  if [ -n "${logs:-}" ] && [ -d "$logs" ]; then
    if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ] || [ "$it_keep" = 1 ]; then
      it_log "logs kept in $logs"
    else
      rm -rf "$logs"
    fi
  fi
  exit "$rc"
}

it_init() {
  BIN=""
  it_keep=${STANCE_TEST_KEEP_LOGS:-0}
  local domain_offset=0
  while [ $# -gt 0 ]; do
    case "$1" in
      --bin) BIN=$2; shift ;;
      --domain) domain_offset=$2; shift ;;
      --keep) it_keep=1 ;;
      *) echo "$it_name: unknown argument $1" >&2; exit 2 ;;
    esac
    shift
  done
  [ -n "$BIN" ] || { echo "$it_name: --bin DIR is required" >&2; exit 2; }
  DOMAIN=$(( ${STANCE_TEST_DOMAIN_BASE:-40} + domain_offset ))
  local prog missing=""
  for prog in stance-sim stance-estimator stance-phase1 stance-phase2 stance-actuation; do
    [ -x "$BIN/$prog" ] || missing="$missing $prog"
  done
  if [ -n "$missing" ]; then
    echo "$it_name: FAIL: not built in $BIN:$missing" >&2
    exit 1
  fi
  logs=$(mktemp -d "${TMPDIR:-/tmp}/stance-it-$it_name.XXXXXX")
  trap it_on_exit EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
  clean_shm
}

# run_set CONFIG [launcher args]: the launcher with this test's domain, logs and bin.
run_set() {
  local config=$1
  shift
  it_log "stance-launch $(basename "$config") --domain $DOMAIN $*"
  local t0 t1
  t0=$(date +%s.%N)
  launch_rc=0
  "$PY" "$LAUNCH" "$config" --bin "$BIN" --logs "$logs" --domain "$DOMAIN" --clean-shm --quiet "$@" ||
    launch_rc=$?
  t1=$(date +%s.%N)
  it_log "stance-launch exited $launch_rc after $("$PY" -c "print('%.1f' % ($t1 - $t0))") s"
}

# start_set CONFIG [launcher args]: run_set in the background, returning once
# the simulator's log says it found the controller (plus a moment for
# discovery), so the test can act on the running set; finish_set waits for the
# launcher and sets $launch_rc from its launch.json. A lockstep run is paced
# at real time (--lockstep-max-rtf 1): the test acts by the wall clock, and on
# an idle host a lockstep set runs about 3 times faster (spy_record_replay's
# 20 s run ended before its last spy; docs/benchmarks.md, "Flaky tests").
start_set() {
  local config=$1
  shift
  run_set "$config" --lockstep-max-rtf 1 "$@" &
  set_pid=$!
  for _ in $(seq 1 300); do
    grep -q "controller found" "$logs/sim.log" 2>/dev/null && break
    sleep 0.1
  done
  sleep 0.3
}
# set_alive: prints 1 while the launcher that start_set started still runs, else 0
# (a spy that joins after the set ended finds nothing: tests check this).
set_alive() { kill -0 "$set_pid" 2>/dev/null && echo 1 || echo 0; }
finish_set() {
  wait "$set_pid" || true
  launch_rc=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["exit_code"])' \
    "$logs/launch.json" 2>/dev/null || echo 1)
}

# it_netns_up PREFIX: a deploy/netns.sh pair PREFIX-plant / PREFIX-ctrl for
# this test, taken down at exit (after the hooks registered before it). Exits
# 77 (skipped) without root or without the capabilities to make namespaces,
# 1 when netns.sh fails otherwise.
it_netns_up() {
  local prefix=$1 up_rc=0
  if [ "$(id -u)" -ne 0 ]; then
    it_log "SKIP: needs root (network namespaces)"
    exit 77
  fi
  "$REPO/deploy/netns.sh" up --prefix "$prefix" >/dev/null || up_rc=$?
  it_cleanup_hooks+=("\"$REPO/deploy/netns.sh\" down --prefix $prefix >/dev/null")
  if [ $up_rc -eq 3 ]; then
    it_log "SKIP: cannot create network namespaces here (no CAP_NET_ADMIN/CAP_SYS_ADMIN)"
    exit 77
  fi
  [ $up_rc -eq 0 ] || { it_log "FAIL: netns.sh up exited $up_rc"; exit 1; }
}

# check "what" 'python expression': passes when the expression (check.py lists
# what it can use: L = launch.json, S = summary.json, stage(), counters(), ...)
# is true; prints it, and why, when not.
check() {
  local what=$1 expr=$2
  it_checks=$((it_checks + 1))
  local out rc=0
  out=$("$PY" "$IT_DIR/check.py" "$logs" "$launch_rc" "$expr" 2>&1) || rc=$?
  if [ $rc -eq 0 ]; then
    it_log "ok    $what"
  else
    it_failures=$((it_failures + 1))
    it_log "FAIL  $what"
    it_log "      $expr ${out:+-> $out}"
  fi
}

# Prints the summary and the controller stages' exit counters (for the ctest log).
show_results() {
  if [ -f "$logs/summary.json" ]; then
    it_log "summary.json: $("$PY" -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))))' "$logs/summary.json" | head -c 3000)"
  else
    it_log "no summary.json"
  fi
}

# Prints summary.json's instance_covers: ticks a standby answered for a late
# primary that kept its input (bus::OwnerRule).
show_covers() {
  [ -f "$logs/summary.json" ] || return 0
  it_log "covers (stage, owner, by, tick, ticks, ms): $("$PY" -c 'import json, sys; print([(c["stage"], c["owner"], c["by"], c["tick"], c["ticks"], round(c["ms"], 1)) for c in json.load(open(sys.argv[1])).get("instance_covers", [])])' "$logs/summary.json")"
}

it_finish() {
  if [ $it_failures -eq 0 ]; then
    it_log "PASS ($it_checks checks)"
    exit 0
  fi
  it_log "FAILED: $it_failures of $it_checks checks"
  for f in "$logs"/*.log; do
    [ -f "$f" ] || continue
    echo "--- tail of $(basename "$f")"
    tail -n 15 "$f"
  done
  exit 1
}
