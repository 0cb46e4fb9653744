#!/usr/bin/env bash
# The README's main command: installs the Debian packages, builds stance and
# runs the main job, printing a summary at the end.
#
# Until the distributed component set lands (issue 4), the main job is the
# in-process closed loop: our quadruped stands 10 s in Simbody under
# estimator → Phase I → Phase II (stance-stand), then the contact-solver demo
# and the solver benchmark.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/deploy/build.sh"
build="${STANCE_BUILD_DIR:-$here/build}"

echo "== stance-stand: the quadruped stands 10 s, controller and simulator in one process =="
stand_rc=0
"$build/bin/stance-stand" --config "$here/deploy/robots/quadruped.json" || stand_rc=$?

echo "== Phase I + Phase II on the standing point-foot quadruped (1000 solves) =="
"$build/bin/stance-solve" contact "$here/tests/data/contact/point_foot_quadruped.json" --repeat 1000 |
  python3 -c '
import json, sys
r = json.load(sys.stdin)
p1, p2, t = r["phase1"], r["phase2"], r["timing"]
print("phase1: %s, %d pivots, normal impulses %s N*s" % (p1["status"], p1["lcp"]["pivots"], ["%.5f" % c for c in p1["impulses"]["normal"]]))
print("phase2: %s, torque norm %.3f N*m (phase1 %.3f), normal impulses %s N*s" % (p2["status"], p2["torque_norm"], p2["torque_norm_phase1"], ["%.5f" % c for c in p2["impulses"]["normal"]]))
for k in ("phase1", "phase2"):
    print("%s time (cold start): min %.1f us, median %.1f us, max %.1f us over %d solves" % (k, 1e6 * t[k]["min_s"], 1e6 * t[k]["median_s"], 1e6 * t[k]["max_s"], t[k]["repeat"]))
'
echo "== stance-bench =="
bench_rc=0
"$build/bin/stance-bench" || bench_rc=$?

echo "== summary =="
case $stand_rc in
  0) echo "stance-stand: the quadruped stood (exit 0)" ;;
  1) echo "stance-stand: the quadruped did NOT stand (exit 1)" ;;
  *) echo "stance-stand: failed to run (exit $stand_rc)" ;;
esac
case $bench_rc in
  0) echo "stance-bench: every answer verified, no reference solver beat Lemke (exit 0)" ;;
  1) echo "stance-bench: some answers failed their checks or fell back to Phase I (exit 1; see the notes above)" ;;
  *) echo "stance-bench: failed to run (exit $bench_rc)" ;;
esac
# The main job is the standing robot; the benchmark's findings are reported above.
exit $stand_rc
