#!/usr/bin/env bash
# deploy/reproduce-paper end to end (issue 17): every run of the paper's
# standing experiment ends, the claims its docs make hold on this build, and
# the five-process set applies the in-process run's torques tick by tick.
#   reproduce_paper.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

it_log "deploy/reproduce-paper --out $logs --domain $DOMAIN"
launch_rc=0
"$PY" "$REPO/deploy/reproduce-paper" --out "$logs" --bin "$BIN" --domain "$DOMAIN" || launch_rc=$?

F='S["fig5"]'
check "reproduce-paper exit 0 (every run ended, the set agreed)" 'rc == 0'
check "every figure and table written" \
  'all(os.path.getsize(os.path.join(logs, f)) > 500 for f in ("fig5_four_feet.png", "fig_touchdown.png", "fig_three_legs.png", "fig5.md", "table1.md", "set.md", "summary.json"))'
check "27 runs of 300 or 4200 ticks, none with an unsolved tick" \
  'len(S["runs"]) == 27 and all(r["ticks"] in (300, 4200) and r["unsolved_ticks"] == 0 for r in S["runs"])'
check "four feet: cold-started Lemke alone chatters, ratio of maxima to Phase II > 1e3 (the paper's Fig. 3 vs 5)" \
  "$F"'["four_feet"]["all"]["lemke-cold"]["ratio"]["max"] > 1e3'
check "four feet after the start: the ratio of maxima > 1e5 for cold Lemke" \
  "$F"'["four_feet"]["after_start"]["lemke-cold"]["ratio"]["max"] > 1e5'
check "four feet: Phase II's largest rate < 10 N·m/s whatever solved Phase I" \
  'all('"$F"'["four_feet"]["all"][p]["phase2"]["max"] < 10 for p in ("lemke", "lemke-cold", "ipopt", "dantzig"))'
check "Phase II's torques do not depend on Phase I's solver (spread < 1e-2 N·m)" \
  'all('"$F"'[s]["phase2_torque_spread_Nm"] < 1e-2 for s in ("four_feet", "touchdown", "three_legs"))'
check "three legs: cold Lemke alone is rougher than Phase II (ratio of maxima > 3)" \
  "$F"'["three_legs"]["three_legs"]["lemke-cold"]["ratio"]["max"] > 3'
check "Table I: every solver timed over 300 ticks, Lemke's Phase I mean below Ipopt's" \
  'all(s["count"] == 300 for s in list(S["table1_ms"]["phase1"].values()) + list(S["table1_ms"]["phase2"].values())) and S["table1_ms"]["phase1"]["lemke"]["mean"] < S["table1_ms"]["phase1"]["ipopt"]["mean"]'
check "the set (Lemke and Ipopt as Phase I): 300 ticks in normal mode, torques equal to the in-process run's" \
  'all(c["ticks_compared"] == 300 and c["normal_mode_ticks"] == 300 and c["ticks_over_tolerance"] == 0 for c in S["set"].values())'
it_finish
