#!/usr/bin/env bash
# No failure, no switch (issue 19, ownership flapping): the failover set
# (every controller stage with a standby) for 4 s in lockstep with a busy
# core beside it (a spinning process at the default priority for the whole
# run). A late tick of the whole chain, or a primary a little behind its
# standby now and then, must not move any stage's input to the standby:
# 0 instance switches (with DDS's deadline-based handover this set switched
# 3205 times in 6 s on a busy machine, docs/benchmarks.md "Ownership"). A
# primary late by more than the takeover time has that tick covered by its
# standby and keeps its input (bus::OwnerRule): such covers are listed in
# summary.json's instance_covers, and the standbys' commands must be theirs.
#   failover_busy.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_name="failover_busy"
it_init "$@"

"$PY" -c 'while True: pass' &
hog=$!
run_set "$SETS/local-failover.json" --timing lockstep --duration 4
kill "$hog" 2>/dev/null
wait "$hog" 2>/dev/null
show_results
show_covers

check "launcher exit 0: nothing crashed" 'rc == 0'
check "summary: verdict stood, all 4000 ticks" 'S.get("verdict") == "stood" and S.get("ticks") == 4000'
check "no instance switch in the run (no stage failed)" \
  'len(S.get("instance_switches", [])) == 0 and S.get("instance_switches_not_kept", 0) == 0'
check "every command came from the primaries (instance 10 of each stage), but for ticks a standby covered for a late primary that kept its input" \
  'all(sum(v for k, v in get(S, "instances." + n, {}).items() if k != "10") <= sum(c["ticks"] for c in S.get("instance_covers", []) if c["stage"] == n and c["owner"] == 10) for n in ("estimator", "phase1", "phase2", "actuation"))'
it_finish
