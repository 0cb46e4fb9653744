#!/usr/bin/env bash
# Soak: runs the realtime set (deploy/sets/local-realtime.json, --timing
# realtime) for MINUTES of wall clock and watches each stage's memory.
#
#   deploy/soak.sh MINUTES [--bin DIR] [--domain N] [--out DIR] [--interval S]
#                  [--threshold-kib K] [--threshold-pct P] [--set FILE]
#
# Every --interval seconds (5) it reads VmRSS, VmHWM and VmRSS's parts
# (RssAnon, RssFile, RssShmem) of the five stages from /proc/PID/status (the
# pids from the launcher's launch.log). The start-up sample is the first one
# at max(30 s, 10 % of the run) after the simulator found the controller; the
# end sample is the last one while it still stepped (before it writes its
# telemetry and summary). Growth = end - start. "memory flat" when, for
# every stage, the private part (RssAnon + RssFile) grew by at most
# max(--threshold-kib (1024), --threshold-pct (0) % of the start-up VmRSS),
# the shared part (RssShmem) by at most the Fast DDS shm segment_size of the
# set's QoS (2 MiB: a segment's pages count once touched, and its buffers go
# round the whole segment in time), and VmHWM by at most the sum of both.
# 1 MiB: RSS moves in 4 KiB pages and glibc's arenas in 64 KiB steps, so
# 1 MiB is 16 such steps above noise, while a leak of one 64-byte block a
# tick (3.7 MiB a minute at 1 kHz) is caught within the first minute and,
# over 30 min, any leak above about 0.6 bytes a tick. No percentage by
# default: the simulator's 634 MiB (per-tick arrays reserved for the whole
# run at its start) would make 2 % a 12 MiB allowance.
# It also reports the launcher's and the simulator's numbers (verdict, late
# commands, missed ticks, solver failures, safe and fallback ticks, overruns),
# the controller stages' exit counters, and late commands / missed ticks per
# minute from telemetry.csv (to see whether they grow over the run).
#
# A progress line every minute. Output in --out DIR (default
# ./stance-logs/soak-<timestamp>): soak.json, soak.md (a markdown table),
# rss.csv (every sample), rss.png (gnuplot, when installed), run/ (the
# launcher's log folder).
#
# Exit codes: 0 healthy (launcher exit 0, robot stood, no solver failure,
# memory flat); 1 a finding (anything else: the JSON says which); 2 bad
# arguments.
set -u
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
usage() { sed -n '2,37p' "$0" | sed 's/^# \{0,1\}//'; }
bad() { echo "soak: $*" >&2; echo "soak: try --help" >&2; exit 2; }
is_num() { [[ $1 =~ ^[0-9]+([.][0-9]+)?$ ]]; }

minutes="" bin="$repo/build/bin" domain=95 out="" interval=5 th_kib=1024 th_pct=0
set_file="$repo/deploy/sets/local-realtime.json"
while [ $# -gt 0 ]; do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --bin | --domain | --out | --interval | --threshold-kib | --threshold-pct | --set)
      [ $# -ge 2 ] || bad "$1 needs a value"
      case "$1" in
        --bin) bin=$2 ;;
        --domain) domain=$2 ;;
        --out) out=$2 ;;
        --interval) interval=$2 ;;
        --threshold-kib) th_kib=$2 ;;
        --threshold-pct) th_pct=$2 ;;
        --set) set_file=$2 ;;
      esac
      shift ;;
    -*) bad "unknown option '$1'" ;;
    *) [ -z "$minutes" ] || bad "one MINUTES only (got '$minutes' and '$1')"; minutes=$1 ;;
  esac
  shift
done
[ -n "$minutes" ] || bad "MINUTES missing (e.g. deploy/soak.sh 30)"
is_num "$minutes" && [ "$(awk -v m="$minutes" 'BEGIN { print (m > 0) }')" = 1 ] ||
  bad "MINUTES must be a positive number, got '$minutes'"
[[ $domain =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || bad "--domain must be 0..232, got '$domain'"
is_num "$interval" && [ "$(awk -v m="$interval" 'BEGIN { print (m >= 0.5) }')" = 1 ] ||
  bad "--interval must be a number of seconds >= 0.5, got '$interval'"
is_num "$th_kib" || bad "--threshold-kib must be a number, got '$th_kib'"
is_num "$th_pct" || bad "--threshold-pct must be a number, got '$th_pct'"
[ -f "$set_file" ] || bad "--set $set_file: no such file"
for p in stance-sim stance-estimator stance-phase1 stance-phase2 stance-actuation; do
  [ -x "$bin/$p" ] || bad "--bin $bin: no executable $p (build first, or --bin DIR)"
done
[ -n "$out" ] || out="$PWD/stance-logs/soak-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$out" || bad "--out $out: cannot create it"
PY=$( [ -x /usr/bin/python3 ] && echo /usr/bin/python3 || command -v python3 )

exec "$PY" - "$repo" "$set_file" "$bin" "$domain" "$out" "$minutes" "$interval" "$th_kib" "$th_pct" <<'PYEOF'
import csv, datetime, json, os, re, shutil, signal, socket, subprocess, sys, time

repo, set_file, bin_dir, domain, out = sys.argv[1:6]
minutes, interval, th_kib, th_pct = (float(x) for x in sys.argv[6:10])
run_dir = os.path.join(out, "run")
duration = minutes * 60.0
STAGES = ("estimator", "phase1", "phase2", "actuation", "sim")


def say(msg):
    print("soak: " + msg, flush=True)


def status(pid):
    """VmRSS, VmHWM, RssAnon, RssFile, RssShmem [KiB] of pid, or None when it is gone
    (or is not a stance stage)."""
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            if b"stance-" not in f.read():
                return None
        with open("/proc/%d/status" % pid) as f:
            text = f.read()
    except OSError:
        return None
    v = dict(re.findall(r"^(VmRSS|VmHWM|RssAnon|RssFile|RssShmem):\s+(\d+) kB", text, re.M))
    if "VmRSS" not in v:
        return None
    return tuple(int(v.get(k, -1)) for k in ("VmRSS", "VmHWM", "RssAnon", "RssFile", "RssShmem"))


cmd = [sys.executable, os.path.join(repo, "deploy", "stance-launch"), set_file,
       "--timing", "realtime", "--duration", "%g" % duration, "--domain", domain,
       "--bin", bin_dir, "--logs", run_dir, "--clean-shm", "--no-plot", "--quiet"]
say("%s" % " ".join(cmd))
say("%g min, samples every %g s, output in %s" % (minutes, interval, out))
launch_out = open(os.path.join(out, "launcher.out"), "w")
t0 = time.monotonic()
started_at = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
launcher = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=launch_out,
                            stderr=subprocess.STDOUT, start_new_session=True)


def forward(num, _frame):
    try:
        launcher.send_signal(num)
    except OSError:
        pass


signal.signal(signal.SIGINT, forward)
signal.signal(signal.SIGTERM, forward)

pids, sim_found_t, samples = {}, None, []
launch_log = os.path.join(run_dir, "launch.log")
STARTED = re.compile(r"started (\S+) \(pid (\d+)\)")
next_sample, next_progress = t0, t0 + 60.0
rows = open(os.path.join(out, "rss.csv"), "w", newline="")
w = csv.writer(rows)
w.writerow(["t_s", "sim_s", "stage", "pid", "vmrss_kib", "vmhwm_kib", "rssanon_kib", "rssfile_kib",
            "rssshmem_kib"])
while True:
    done = launcher.poll() is not None
    now = time.monotonic()
    try:
        with open(launch_log, errors="replace") as f:
            text = f.read()
        for name, pid in STARTED.findall(text):
            pids.setdefault(name, int(pid))
        if sim_found_t is None and re.search(r"sim ready at t=", text):
            sim_found_t = now
    except OSError:
        pass
    if done:
        break
    if now >= next_sample:
        next_sample += interval
        t = now - t0
        sim_s = None if sim_found_t is None else now - sim_found_t
        for name in STAGES:
            if name in pids:
                st = status(pids[name])
                if st is not None:
                    samples.append((t, sim_s, name) + st)
                    w.writerow(["%.1f" % t, "" if sim_s is None else "%.1f" % sim_s, name,
                                pids[name]] + list(st))
        rows.flush()
    if now >= next_progress:
        next_progress += 60.0
        last = {}
        for s in samples:
            last[s[2]] = s
        first = {}
        for s in samples:
            first.setdefault(s[2], s)
        parts = ["%s %.1f MiB (%+d KiB)" % (n, last[n][3] / 1024.0, last[n][3] - first[n][3])
                 for n in STAGES if n in last]
        say("%.0f of %g min: alive %d/5; RSS %s" % ((now - t0) / 60.0, minutes,
            sum(1 for n in pids if status(pids[n]) is not None), ", ".join(parts) or "-"))
    time.sleep(0.25)
rows.close()
launch_out.close()
launch_rc = launcher.returncode
wall = time.monotonic() - t0
say("launcher exited %d after %.1f min" % (launch_rc, wall / 60.0))


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


L = load(os.path.join(run_dir, "launch.json")) or {}
S = load(os.path.join(run_dir, "summary.json")) or {}
findings = []
if launch_rc != 0:
    findings.append("launcher exit %d (%s)" % (launch_rc, L.get("result", "no launch.json")))
if not S:
    findings.append("no summary.json")
elif S.get("verdict") != "stood":
    findings.append("verdict %s %s" % (S.get("verdict"), S.get("reason", "")))
if S.get("solver_failures"):
    findings.append("%d solver failures" % S["solver_failures"])
for c in L.get("crashed", []):
    findings.append("stage %s crashed" % c)

# Start-up sample: the first at max(30 s, 10 % of the run) of simulated wall time.
warm = max(30.0, 0.1 * duration)
# The set's QoS file (its "qos", else the nodes' default) and its largest shm segment_size.
try:
    set_cfg = json.load(open(set_file))
    qos_file = os.path.join(os.path.dirname(os.path.abspath(set_file)), set_cfg["qos"]) \
        if isinstance(set_cfg.get("qos"), str) else os.path.join(repo, "deploy", "qos",
                                                                  "stance_profiles.xml")
    sizes = [int(x) for x in re.findall(r"<segment_size>\s*(\d+)\s*</segment_size>",
                                        open(qos_file).read())]
    shm_kib = max(sizes) / 1024.0 if sizes else 0.0
except (OSError, ValueError):
    qos_file, shm_kib = None, 0.0
t_ticks = S.get("wall_s") if isinstance(S.get("wall_s"), (int, float)) else duration
procs = {}
for name in STAGES:
    mine = [s for s in samples if s[2] == name and s[1] is not None]
    stage_rec = next((x for x in L.get("stages", []) if x.get("name") == name), {})
    rec = {"pid": pids.get(name), "samples": len(mine), "exit_code": stage_rec.get("exit_code"),
           "signal": stage_rec.get("signal_name"), "crashed": stage_rec.get("crashed")}
    # The end sample: the last one while the simulator still ticked (its wall_s
    # counts from about when the launcher saw it find the controller); after
    # that it builds its telemetry CSV and summary, +14 MiB for 30 min.
    after = [s for s in mine if warm <= s[1] <= t_ticks]
    if len(after) < 2:
        rec["verdict"] = "too short"
        findings.append("%s: fewer than 2 samples after start-up (%g s)" % (name, warm))
        procs[name] = rec
        continue
    a, b = after[0], after[-1]
    limit = max(th_kib, th_pct / 100.0 * a[3])
    rec.update({
        "start_t_s": round(a[1], 1), "end_t_s": round(b[1], 1),
        "first_vmrss_kib": mine[0][3],
        "start_vmrss_kib": a[3], "end_vmrss_kib": b[3], "vmrss_growth_kib": b[3] - a[3],
        "max_vmrss_kib": max(s[3] for s in after),
        "start_vmhwm_kib": a[4], "end_vmhwm_kib": b[4], "vmhwm_growth_kib": b[4] - a[4],
        # Where VmRSS grew: heap and stacks (anon), mapped files, shared memory
        # (Fast DDS's shm segments: pages count once a process touched them).
        "rssanon_growth_kib": b[5] - a[5], "rssfile_growth_kib": b[6] - a[6],
        "rssshmem_growth_kib": b[7] - a[7],
        "threshold_kib": round(limit, 1),
    })
    # Least-squares slope of VmRSS after start-up [KiB/min].
    xs, ys = [s[1] / 60.0 for s in after], [s[3] for s in after]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    den = sum((x - mx) ** 2 for x in xs)
    rec["vmrss_slope_kib_per_min"] = round(sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / den, 2) \
        if den > 0 else None
    # Private memory (anon + file) against the limit; shared memory against the
    # Fast DDS shm segment size: a segment's pages count in RssShmem once the
    # process touched them, and its buffers go round the whole segment in time.
    private = rec["rssanon_growth_kib"] + rec["rssfile_growth_kib"]
    shm = rec["rssshmem_growth_kib"]
    rec["private_growth_kib"] = private
    flat = private <= limit and shm <= shm_kib and \
        rec["vmhwm_growth_kib"] <= limit + max(0, shm)
    rec["verdict"] = "flat" if flat else "grew"
    if not flat:
        findings.append("%s: memory grew after start-up: VmRSS %+d KiB (anon + file %+d, shmem %+d), "
                        "VmHWM %+d KiB (limits %.0f KiB, shmem %.0f KiB)"
                        % (name, rec["vmrss_growth_kib"], private, shm, rec["vmhwm_growth_kib"],
                           limit, shm_kib))
    c = stage_rec.get("counters")
    if isinstance(c, dict):
        rec["counters"] = {k: c.get(k) for k in ("inputs", "outputs", "stale", "mismatched",
                                                 "failures", "fallbacks", "safe") if k in c}
    procs[name] = rec

# Late commands and missed ticks per minute (telemetry 'command': 2 late, never
# arrived = missed; 3 late, arrived afterwards).
per_min = []
tel = os.path.join(run_dir, "telemetry.csv")
if os.path.isfile(tel):
    with open(tel) as f:
        r = csv.reader(f)
        head = next(r, [])
        if "command" in head and "t" in head:
            ic, it = head.index("command"), head.index("t")
            for row in r:
                try:
                    m, c = int(float(row[it]) // 60), row[ic]
                except (ValueError, IndexError):
                    continue
                while len(per_min) <= m:
                    per_min.append({"minute": len(per_min), "ticks": 0, "late": 0, "missed": 0})
                per_min[m]["ticks"] += 1
                if c in ("2", "3"):
                    per_min[m]["late"] += 1
                if c == "2":
                    per_min[m]["missed"] += 1

keys = ("verdict", "reason", "ticks", "simulated_s", "wall_s", "real_time_factor", "late_commands",
        "late_arrivals", "late_applied", "missed_ticks", "max_consecutive_missed", "overruns",
        "solver_failures", "safe_ticks", "fallback_ticks", "stale_commands", "rejected_commands",
        "base_height_error_m", "tilt_deg", "foot_slip_m", "foot_slip_window_s",
        "foot_slip_stance_m", "foot_slide_m", "max_dtau_dt_Nm_per_s")
memory_flat = bool(procs) and all(p.get("verdict") == "flat" for p in procs.values())
try:
    load_avg = os.getloadavg()
except OSError:
    load_avg = None
report = {
    "started_at": started_at, "host": socket.gethostname(), "cpus": os.cpu_count(),
    "load_avg_at_end": [round(x, 2) for x in load_avg] if load_avg else None,
    "command": cmd, "minutes": minutes, "interval_s": interval, "startup_s": warm,
    "threshold": {"kib": th_kib, "pct_of_start_vmrss": th_pct, "shmem_kib": shm_kib,
                  "rule": "growth after start-up of RssAnon + RssFile <= max(%g KiB, %g %% of the "
                          "start-up VmRSS), of RssShmem <= %g KiB (the Fast DDS shm segment_size "
                          "of %s), of VmHWM <= the first limit + the RssShmem growth"
                  % (th_kib, th_pct, shm_kib, os.path.relpath(qos_file, repo) if qos_file else "-")},
    "launcher_exit": launch_rc, "wall_min": round(wall / 60.0, 2),
    "summary": {k: S.get(k) for k in keys if k in S},
    "processes": procs, "late_per_minute": per_min,
    "memory": "flat" if memory_flat else "not flat",
    "findings": findings, "healthy": not findings,
    "logs": run_dir,
}

# gnuplot: VmRSS over time per process.
png = None
if shutil.which("gnuplot") and samples:
    dat = os.path.join(out, "rss.dat")
    with open(dat, "w") as f:
        for name in STAGES:
            f.write("# %s: minutes, VmRSS MiB, VmHWM MiB, VmRSS - first sample KiB\n" % name)
            mine = [s for s in samples if s[2] == name and s[1] is not None]
            for s in mine:
                f.write("%.1f %.3f %.3f %d\n" % (s[1] / 60.0, s[3] / 1024.0, s[4] / 1024.0,
                                                 s[3] - mine[0][3]))
            f.write("\n\n")
    png = os.path.join(out, "rss.png")
    gp = ('if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) { set terminal pngcairo size 1400,800 '
          'enhanced font "Sans,10" } else { set terminal png size 1400,800 }\n'
          'set output "%s"\nset grid\nset key outside right top noenhanced\n'
          'set multiplot layout 2,1 title "stance soak: memory per process (%g min, realtime set); '
          'dashed: the start-up sample" noenhanced\n'
          'set arrow 1 from %g, graph 0 to %g, graph 1 nohead dt 2\n'
          'set title "VmRSS [MiB], log scale"\nset logscale y\nset ylabel "MiB"\n'
          'plot ' % (png, minutes, warm / 60.0, warm / 60.0) +
          ", ".join('"%s" index %d using 1:2 with lines lw 2 title "%s"' % (dat, i, n)
                    for i, n in enumerate(STAGES)) + "\n" +
          'unset logscale y\nset title "VmRSS growth since the first sample [KiB]"\nset ylabel "KiB"\n'
          'set xlabel "minutes since the simulator found the controller"\n'
          'plot ' + ", ".join('"%s" index %d using 1:4 with steps lw 2 title "%s"' % (dat, i, n)
                              for i, n in enumerate(STAGES)) + "\nunset multiplot\n")
    r = subprocess.run(["gnuplot"], input=gp, universal_newlines=True,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if r.returncode != 0 or not os.path.isfile(png):
        say("gnuplot failed: %s" % r.stdout.strip()[-300:])
        png = None
report["plot"] = png

with open(os.path.join(out, "soak.json"), "w") as f:
    json.dump(report, f, indent=2)
    f.write("\n")


def mib(k):
    return "%.1f" % (k / 1024.0)


md = ["# Soak %s, %g min, %s (%d CPUs)" % (started_at, minutes, report["host"], os.cpu_count()), "",
      "| process | VmRSS first | VmRSS at %.0f s | VmRSS end | growth | of it anon / file / shmem | VmHWM growth | slope | limit | memory |"
      % warm, "|---|---|---|---|---|---|---|---|---|---|"]
for name in STAGES:
    p = procs.get(name, {})
    if "start_vmrss_kib" not in p:
        md.append("| %s | - | - | - | - | - | - | - | - | %s |" % (name, p.get("verdict", "no samples")))
        continue
    md.append("| %s | %s MiB | %s MiB | %s MiB | %+d KiB | %+d / %+d / %+d KiB | %+d KiB | %s KiB/min | %.0f KiB | %s |" % (
        name, mib(p["first_vmrss_kib"]), mib(p["start_vmrss_kib"]), mib(p["end_vmrss_kib"]),
        p["vmrss_growth_kib"], p["rssanon_growth_kib"], p["rssfile_growth_kib"],
        p["rssshmem_growth_kib"], p["vmhwm_growth_kib"], p["vmrss_slope_kib_per_min"],
        p["threshold_kib"], p["verdict"]))
sm = report["summary"]
md += ["", "Simulator: verdict %s, %s ticks, real-time factor %s, late commands %s, missed ticks %s "
       "(longest run %s), overruns %s, solver failures %s, safe ticks %s, fallback ticks %s." % tuple(
           sm.get(k, "-") for k in ("verdict", "ticks", "real_time_factor", "late_commands",
                                    "missed_ticks", "max_consecutive_missed", "overruns",
                                    "solver_failures", "safe_ticks", "fallback_ticks"))]
md += ["", "Stand: base height error %s m, tilt %s deg, foot slip %s m over the last %s s of a stance "
       "(%s m over a whole stance), foot slide %s m." % tuple(
           sm.get(k, "-") for k in ("base_height_error_m", "tilt_deg", "foot_slip_m",
                                    "foot_slip_window_s", "foot_slip_stance_m", "foot_slide_m"))]
if per_min:
    md += ["", "Late commands / missed ticks per minute: " +
           ", ".join("%d/%d" % (m["late"], m["missed"]) for m in per_min)]
md += ["", "Memory: **%s** (%s). Launcher exit %d. Findings: %s." % (
    report["memory"], report["threshold"]["rule"], launch_rc, "; ".join(findings) or "none")]
with open(os.path.join(out, "soak.md"), "w") as f:
    f.write("\n".join(md) + "\n")
print("\n".join(md))
say("report: %s, %s%s" % (os.path.join(out, "soak.json"), os.path.join(out, "soak.md"),
                           ", " + png if png else ""))
say("healthy" if not findings else "FINDING: " + "; ".join(findings))
sys.exit(0 if not findings else 1)
PYEOF
