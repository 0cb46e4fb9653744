#!/usr/bin/env bash
# deploy/soak.sh for STANCE_SOAK_MINUTES (default 1; 0 skips: exit 77) on the
# realtime set: it ran, its report (soak.json, soak.md) exists with VmRSS and
# VmHWM samples of all five stages, and the robot stood. Memory flatness over
# one minute is noise-prone, so it is printed, not asserted; late commands
# and missed ticks depend on the machine's load and are printed too.
#   soak.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
minutes=${STANCE_SOAK_MINUTES:-1}
if [ "$minutes" = 0 ]; then echo "[soak] STANCE_SOAK_MINUTES=0: skipped"; exit 77; fi
it_init "$@"

it_log "deploy/soak.sh $minutes --domain $DOMAIN"
soak_rc=0
"$REPO/deploy/soak.sh" "$minutes" --bin "$BIN" --domain "$DOMAIN" --out "$logs/soak" ||
  soak_rc=$?
it_log "deploy/soak.sh exited $soak_rc"
# check.py reads launch.json and summary.json from the log folder.
ln -sf soak/run/launch.json "$logs/launch.json"
ln -sf soak/run/summary.json "$logs/summary.json"
launch_rc=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["exit_code"])' \
  "$logs/launch.json" 2>/dev/null || echo 1)
cat "$logs/soak/soak.md" 2>/dev/null
R='json.load(open(os.path.join(logs, "soak", "soak.json")))'

check "soak.sh ran to its verdict (exit 0 healthy or 1 a finding, not 2)" "$soak_rc in (0, 1)"
check "soak.json and soak.md written" \
  'os.path.isfile(os.path.join(logs, "soak", "soak.json")) and os.path.getsize(os.path.join(logs, "soak", "soak.md")) > 0'
check "the launcher exited 0, nothing crashed" 'rc == 0 and L["crashed"] == []'
check "summary: verdict stood" 'S.get("verdict") == "stood"'
check "soak.json: the run took about $minutes min of wall clock" \
  "abs($R[\"wall_min\"] - $minutes) < 0.5 + 0.1 * $minutes"
check "soak.json: all five stages sampled after start-up, with VmRSS and VmHWM" \
  "all($R[\"processes\"][n].get(\"samples\", 0) >= 5 and $R[\"processes\"][n].get(\"end_vmrss_kib\", 0) > 0 and $R[\"processes\"][n].get(\"end_vmhwm_kib\", 0) >= $R[\"processes\"][n][\"end_vmrss_kib\"] for n in (\"estimator\", \"phase1\", \"phase2\", \"actuation\", \"sim\"))"
check "soak.json: late commands, missed ticks and solver failures reported" \
  "all(k in $R[\"summary\"] for k in (\"late_commands\", \"missed_ticks\", \"solver_failures\")) and len($R[\"late_per_minute\"]) >= 1"
check "rss.csv has samples" 'sum(1 for _ in open(os.path.join(logs, "soak", "rss.csv"))) > 10'
it_finish
