#!/usr/bin/env bash
# The README's main command: installs the Debian packages, builds stance and
# runs the main job, with a summary at the end.
#
# The main job is the distributed component set: the Simbody simulator and
# the estimator, Phase I, Phase II and actuation processes on typed DDS
# topics over shared memory (deploy/sets/local-lockstep.json), started,
# watched and stopped by deploy/stance-launch. The quadruped stands for 1 s,
# then trots forward at 0.3 m/s for 9 s (the motion layer's trot; Phase I's
# tracking objective); the launcher collects the logs, the simulator's
# summary and telemetry, and plots torques and per-stage latency (run.png).
# Then the same controller in one process (stance-stand), as the baseline
# that shows what the DDS hops cost, and base_path.png: the base's path over
# the set and in one process against the desired path.
#   deploy/run-demo.sh [stance-launch options, e.g. --timing realtime]
# Logs: ${STANCE_DEMO_LOGS:-<repo>/stance-logs/demo-<date>}.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/deploy/build.sh"
build="${STANCE_BUILD_DIR:-$here/build}"
logs="${STANCE_DEMO_LOGS:-$here/stance-logs/demo-$(date +%Y%m%d-%H%M%S)}"
PY=$([ -x /usr/bin/python3 ] && echo /usr/bin/python3 || command -v python3)

echo "== the distributed set: simulator + estimator + Phase I + Phase II + actuation over DDS, 10 s: stand 1 s, then trot at 0.3 m/s =="
launch_rc=0
"$PY" "$here/deploy/stance-launch" "$here/deploy/sets/local-lockstep.json" \
  --bin "$build/bin" --logs "$logs" --clean-shm --duration 10 --motion trot "$@" || launch_rc=$?

echo "== the baseline: the same controller and simulator in one process (stance-stand), the same trot =="
stand_rc=0
"$build/bin/stance-stand" --config "$here/deploy/robots/quadruped.json" --motion trot \
  --duration 10 --quiet --telemetry "$logs/stance-stand.csv" \
  >"$logs/stance-stand.json" 2>"$logs/stance-stand.log" || stand_rc=$?
tail -n 1 "$logs/stance-stand.log" || true

# The base's path (world x and y against time): over the set (the simulator's
# telemetry) and in one process, with the desired path of the in-process run.
if command -v gnuplot >/dev/null && [ -f "$logs/telemetry.csv" ] && [ -f "$logs/stance-stand.csv" ]; then
  set_x=$(head -1 "$logs/telemetry.csv" | tr ',' '\n' | grep -n '^base_x$' | cut -d: -f1)
  gnuplot <<GP || echo "run-demo: base_path.png not written (gnuplot failed)"
set terminal pngcairo size 1100,700
set output "$logs/base_path.png"
set datafile separator ","
set multiplot layout 2,1 title "stance: trot at 0.3 m/s, base path"
set ylabel "x [m]"
set key left top
plot "$logs/stance-stand.csv" using 1:5 every 10 with lines lw 3 lc rgb "#bbbbbb" title "desired (in one process)", \
     "$logs/stance-stand.csv" using 1:2 every 10 with lines lc rgb "#1f77b4" title "in one process", \
     "$logs/telemetry.csv" using 2:$set_x every 10 with lines lc rgb "#d62728" title "over DDS (5 processes)"
set xlabel "t [s]"
set ylabel "y [m]"
plot "$logs/stance-stand.csv" using 1:6 every 10 with lines lw 3 lc rgb "#bbbbbb" title "desired (in one process)", \
     "$logs/stance-stand.csv" using 1:3 every 10 with lines lc rgb "#1f77b4" title "in one process", \
     "$logs/telemetry.csv" using 2:$((set_x + 1)) every 10 with lines lc rgb "#d62728" title "over DDS (5 processes)"
unset multiplot
GP
fi

echo "== summary =="
"$PY" - "$logs" "$launch_rc" "$stand_rc" <<'EOF'
import json, os, sys
logs, launch_rc, stand_rc = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def load(name):
    try:
        with open(os.path.join(logs, name)) as f:
            text = f.read().strip()
        return json.loads(text.splitlines()[-1]) if text else {}
    except (OSError, ValueError, IndexError):
        return {}
s, b = load("summary.json"), load("stance-stand.json")
meaning = {0: "ok", 4: "the robot fell", 5: "a stage crashed", 2: "bad config", 1: "failed"}
print("launcher: exit %d (%s), logs in %s" % (launch_rc, meaning.get(launch_rc, "failed"), logs))
if s:
    print("verdict %s%s; %d ticks (%s, %s), real-time factor %.2f" % (
        s["verdict"], (" (%s)" % s["reason"]) if s.get("reason") else "", s["ticks"], s["timing"],
        s["motion"], s["real_time_factor"]))
    print("base height error %.4f m, tilt %.3f deg, largest |dtau/dt| %.1f N*m/s (%s at %.3f s)" % (
        s["base_height_error_m"], s["tilt_deg"], s["max_dtau_dt_Nm_per_s"], s["max_dtau_dt_joint"],
        s["max_dtau_dt_t_s"]))
    if "base_travel_m" in s:
        v = s.get("base_velocity_last_s_m_s", [0, 0])
        print("base travelled %.3f m; speed over the last second %.3f m/s (x), %.3f m/s (y)" % (
            s["base_travel_m"], v[0], v[1]))
    print("missed ticks %d, late commands %d, solver failures %d, modes normal/fallback/safe %d/%d/%d" % (
        s["missed_ticks"], s["late_commands"], s["solver_failures"], s["modes"]["normal"],
        s["modes"]["fallback"], s["modes"]["safe"]))
    print("%-18s %10s %10s %10s" % ("latency [us]", "median", "p99", "max"))
    for k in ("estimator", "phase1", "phase2", "actuation", "hop_state", "hop_problem",
              "hop_phase1", "hop_phase2", "hop_command", "state_to_command"):
        l = s["latency"][k]
        print("%-18s %10.1f %10.1f %10.1f" % (k, l["median_us"], l["p99_us"], l["max_us"]))
else:
    print("no simulator summary: see %s/launch.log" % logs)
if b:
    c = b.get("controller_latency", {})
    print("in one process (stance-stand): verdict %s, controller median %.1f us, p99 %.1f us, max %.1f us" % (
        b.get("verdict"), c.get("median_us", 0), c.get("p99_us", 0), c.get("max_us", 0)))
    w = b.get("walk")
    if w:
        print("  walk: %.3f m/s achieved of %.3f commanded, heading drift %.2f deg, base path error %.4f m, "
              "slip per stance %.4f m, %d swings" % (
                  w["achieved_speed_m_s"], w["commanded_speed_m_s"], w["heading_drift_deg"],
                  b["base_path_error_m"], b["foot_slip_m"], w["swings"]))
    if s and c.get("median_us"):
        print("distributed state-to-command / in-process controller, median: %.1fx" % (
            s["latency"]["state_to_command"]["median_us"] / c["median_us"]))
else:
    print("stance-stand: no summary (exit %d; see %s/stance-stand.log)" % (stand_rc, logs))
for name in ("run.png", "base_path.png"):
    png = os.path.join(logs, name)
    print("plot: %s" % (png if os.path.isfile(png) else name + " not written (gnuplot missing?)"))
EOF
exit $launch_rc
