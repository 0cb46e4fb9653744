#!/usr/bin/env python3
"""Runs the command blocks of the docs against a build, so a doc cannot drift
from the programs (docs.commands in ctest; docs/README.md of tests/docs).

A code block (indented by four spaces, or fenced) is a command block when its
first word is one of our programs (stance-*, deploy/..., build/bin/...,
ctest, cmake, gnuplot). Each must be marked by an HTML comment on the line
before it (invisible when the Markdown is rendered):

  <!-- check -->                      run it: exit 0
  <!-- check: exit=2 creates=a,b timeout=60 stderr=REGEX stdout=REGEX -->
                                      run it: that exit code, those files
                                      made, that text on stderr/stdout
  <!-- check: synopsis -->            a usage line: each --flag in it is in
                                      the program's --help
  <!-- check: synopsis complete -->   ... and each flag of --help is in it
  <!-- check: with-set=SET.json ... -->
                                      run it while SET runs (started on the
                                      check's domain, stopped after)
  <!-- check: stand-config -->        a JSON robot config: written next to
                                      deploy/robots' files, stance-stand
                                      stands it for 1 s
  <!-- check: set-config -->          a JSON set config: in a sets/ folder
                                      beside deploy's robots/ and qos/,
                                      stance-launch --dry-run accepts it
  <!-- check: long (why) -->          not run: a long run, a root-only step,
                                      another host; the reason is shown
A block whose lines start with "$ " is a transcript: those lines are run,
and each line of output it shows must match a line the commands printed
(numbers may differ). Diagrams (box-drawing characters) are not commands.
A block is run by bash -e -o pipefail in a fresh folder holding links to the
repository's top-level entries (build/ pointing at the build under test), so
what it writes stays out of the checkout; our programs are on PATH, and
a DDS domain of its own ($STANCE_TEST_DOMAIN_BASE + --domain-offset) replaces
the domains the docs name, and is added to stance-launch lines without one,
so that the check does not see another test's set.

  check_docs.py --source DIR --build DIR [--domain-offset N] [--only FILE] [--list]
Exit 0 when every marked block holds and no command block is unmarked, 1
otherwise (each failure named by file and line), 2 for bad arguments.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

DOC_FILES = ["README.md", "docs"]
COMMAND_START = re.compile(
    r"^(\$ )?(sudo )?([A-Z_]+=\S+ )*((deploy/|build/bin/|\./build/bin/)\S+|stance-[a-z0-9-]+|ctest|cmake|gnuplot"
    r"|fastdds|tshark|idlc)(\s|$)")
MARK = re.compile(r"^\s*<!--\s*check(?::\s*(.*?))?\s*-->\s*$")
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
DOMAIN = re.compile(r"--domain \d+")


class Block:
    def __init__(self, path, line, text, mark):
        self.path, self.line, self.text, self.mark = path, line, text, mark

    @property
    def where(self):
        return "%s:%d" % (self.path, self.line)

    def first_command(self):
        for l in self.text.splitlines():
            if l.strip() and not l.lstrip().startswith("#"):
                return l.strip()
        return ""


def blocks_of(path, rel):
    """(Block, ...) of one Markdown file: indented and fenced code blocks."""
    lines = open(path, encoding="utf-8").read().split("\n")
    out, i = [], 0
    while i < len(lines):
        l = lines[i]
        prev = lines[i - 1] if i > 0 else ""
        mark_line = next((lines[k] for k in range(i - 1, -1, -1) if lines[k].strip()), "")
        mark = MARK.match(mark_line)
        mark = (mark.group(1) or "") if mark else None
        if l.startswith("```"):
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            out.append(Block(rel, i + 2, "\n".join(lines[i + 1:j]), mark))
            i = j + 1
            continue
        if l.startswith("    ") and l.strip() and prev.strip() == "" and not in_list(lines, i):
            j = i
            while j < len(lines) and (lines[j].startswith("    ") or
                                      (not lines[j].strip() and j + 1 < len(lines) and lines[j + 1].startswith("    "))):
                j += 1
            out.append(Block(rel, i + 1, "\n".join(x[4:] for x in lines[i:j]), mark))
            i = j
            continue
        i += 1
    return out


def in_list(lines, i):
    """True when line i continues a list item (indented text, not code)."""
    for k in range(i - 1, -1, -1):
        s = lines[k]
        if not s.strip():
            continue
        return bool(re.match(r"^\s*([-*]|\d+\.)\s", s)) and not s.startswith("    ")
    return False


def parse_mark(text):
    """'exit=2 creates=a,b long (why)' -> dict."""
    opts = {"kind": "run", "exit": 0, "creates": [], "timeout": 120.0, "stderr": None, "stdout": None,
            "with_set": None}
    text = text.strip()
    if text.startswith("long"):
        opts["kind"] = "long"
        opts["why"] = text[4:].strip(" ()") or "long"
        return opts
    if text.startswith("set-config"):
        opts["kind"] = "set-config"
        return opts
    if text.startswith("stand-config"):
        opts["kind"] = "stand-config"
        return opts
    if text.startswith("synopsis"):
        opts["kind"] = "synopsis"
        opts["complete"] = "complete" in text.split()
        return opts
    for m in re.finditer(r"([\w-]+)=('([^']*)'|\S+)", text):
        key, value = m.group(1), m.group(3) if m.group(3) is not None else m.group(2)
        if key == "exit":
            opts["exit"] = int(value)
        elif key == "creates":
            opts["creates"] = [v for v in value.split(",") if v]
        elif key == "timeout":
            opts["timeout"] = float(value)
        elif key in ("stderr", "stdout"):
            opts[key] = value
        elif key == "with-set" or key == "with_set":
            opts["with_set"] = value
        else:
            raise ValueError("unknown key '%s'" % key)
    return opts


def workdir(source, build):
    d = tempfile.mkdtemp(prefix="stance-docs-")
    for name in os.listdir(source):
        if name in ("build", ".git") or name.startswith("build-"):
            continue
        os.symlink(os.path.join(source, name), os.path.join(d, name))
    os.symlink(os.path.abspath(build), os.path.join(d, "build"))
    return d


def environment(source, build):
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([os.path.join(os.path.abspath(build), "bin"),
                                   os.path.join(source, "deploy"), env.get("PATH", "")])
    return env


def start_set(d, set_file, domain, env):
    """Starts SET in the background on `domain`; returns the launcher once the simulator is ready."""
    log = open(os.path.join(d, "set.out"), "w")
    p = subprocess.Popen([os.path.join(d, "deploy", "stance-launch"), set_file, "--domain", str(domain),
                          "--duration", "60", "--logs", os.path.join(d, "set-logs"), "--no-plot"],
                         cwd=d, env=env, stdout=log, stderr=subprocess.STDOUT)
    end = time.monotonic() + 60
    while time.monotonic() < end and p.poll() is None:
        if "sim ready" in open(os.path.join(d, "set.out")).read():
            return p, None
        time.sleep(0.2)
    return p, "the set %s did not get ready: %s" % (set_file, open(os.path.join(d, "set.out")).read()[-300:])


def stop_set(p):
    if p.poll() is None:
        p.terminate()
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def transcript(text):
    """(commands, expected output lines) of a block with "$ " lines; (text, []) otherwise."""
    lines = text.splitlines()
    if not any(l.startswith("$ ") for l in lines):
        return text, []
    commands = [l[2:] for l in lines if l.startswith("$ ")]
    shown = [l for l in lines if l.strip() and not l.startswith("$ ")]
    return "\n".join(commands), shown


def shown_in(line, printed):
    """The output line the doc shows matches a printed one, numbers aside."""
    number = r"-?[0-9][0-9.e+-]*"
    parts = re.split(number, line.strip())
    pattern = number.join(re.escape(p) for p in parts)
    return any(re.fullmatch(pattern, l.strip()) for l in printed.splitlines())


def on_domain(line, domain):
    """A stance-launch line without --domain gets the check's (the set's own may be in use)."""
    if not re.match(r"^\s*(deploy/)?stance-launch\s", line) or "--domain" in line or "--dry-run" in line:
        return line
    m = re.match(r"^(.*?)(\s*&\s*)?$", line)
    return "%s --domain %d%s" % (m.group(1), domain, m.group(2) or "")


def run_block(block, opts, source, build, domain, env):
    d = workdir(source, build)
    script, shown = transcript(block.text)
    script = DOMAIN.sub("--domain %d" % domain, script)
    script = "\n".join(on_domain(l, domain) for l in script.splitlines())
    launcher, problem = (start_set(d, opts["with_set"], domain, env) if opts["with_set"] else (None, None))
    if problem:
        stop_set(launcher)
        return [problem], 0.0
    t0 = time.monotonic()
    try:
        p = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script], cwd=d, env=env,
                           capture_output=True, text=True, timeout=opts["timeout"])
        code, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as e:
        code, out, err = "timeout", (e.stdout or b"").decode(errors="replace"), (e.stderr or b"").decode(errors="replace")
    seconds = time.monotonic() - t0
    if launcher is not None:
        stop_set(launcher)
    problems = ["the doc shows '%s', not printed" % l for l in shown if not shown_in(l, out + err)]
    if code != opts["exit"]:
        problems.append("exit %s, the doc says %s" % (code, opts["exit"]))
    for f in opts["creates"]:
        if not os.path.exists(os.path.join(d, f)):
            problems.append("%s was not made" % f)
    for key, text in (("stderr", err), ("stdout", out)):
        if opts[key] and not re.search(opts[key], text):
            problems.append("%s does not match /%s/" % (key, opts[key]))
    if problems:
        tail = (err.strip().splitlines() or out.strip().splitlines() or [""])[-3:]
        problems.append("last lines: " + " | ".join(tail))
    else:
        shutil.rmtree(d, ignore_errors=True)
    return problems, seconds


def check_stand_config(block, source, build, env):
    """A robot config of the docs, written next to deploy/robots' files, stands 1 s."""
    d = tempfile.mkdtemp(prefix="stance-docs-config-")
    robots = os.path.join(source, "deploy", "robots")
    for name in os.listdir(robots):
        os.symlink(os.path.join(robots, name), os.path.join(d, name))
    config = os.path.join(d, "doc-config.json")
    with open(config, "w") as f:
        f.write(block.text)
    p = subprocess.run(["stance-stand", "--config", config, "--duration", "1", "--quiet"], cwd=d, env=env,
                       capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        return ["stance-stand --config (the doc's JSON) --duration 1: exit %d: %s" % (
            p.returncode, " | ".join(p.stderr.strip().splitlines()[-2:]))]
    shutil.rmtree(d, ignore_errors=True)
    return []


def check_set_config(block, source, build, env):
    """A set config of the docs, written in a sets/ folder beside deploy's robots/ and qos/,
    passes stance-launch --dry-run."""
    d = tempfile.mkdtemp(prefix="stance-docs-set-")
    for name in ("robots", "qos"):
        os.symlink(os.path.join(source, "deploy", name), os.path.join(d, name))
    os.mkdir(os.path.join(d, "sets"))
    config = os.path.join(d, "sets", "doc-set.json")
    with open(config, "w") as f:
        f.write(block.text)
    p = subprocess.run(["stance-launch", config, "--dry-run", "--bin", os.path.join(os.path.abspath(build), "bin")],
                       cwd=d, env=env, capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        return ["stance-launch (the doc's set) --dry-run: exit %d: %s" % (
            p.returncode, " | ".join(p.stderr.strip().splitlines()[-2:]))]
    shutil.rmtree(d, ignore_errors=True)
    return []


def check_synopsis(block, opts, source, build, env):
    first = block.first_command().split()
    program = first[1] if first[0] == "$" else first[0]
    try:
        p = subprocess.run([program, "--help"], cwd=source, env=env, capture_output=True, text=True, timeout=30)
    except FileNotFoundError:
        return ["%s: no such program on the build's PATH" % program]
    if p.returncode != 0:
        return ["%s --help: exit %d" % (program, p.returncode)]
    helped = set(FLAG.findall(p.stdout + p.stderr))
    # A program with subcommands (stance-solve lcp ...): their --help too.
    for line in block.text.splitlines():
        words = line.split()
        if len(words) > 1 and words[0] == program and re.fullmatch(r"[a-z][a-z-]*", words[1]):
            q = subprocess.run([program, words[1], "--help"], cwd=source, env=env, capture_output=True,
                               text=True, timeout=30)
            if q.returncode == 0:
                helped |= set(FLAG.findall(q.stdout + q.stderr))
    shown = set(FLAG.findall(block.text))
    problems = ["%s is not in %s --help" % (f, program) for f in sorted(shown - helped)]
    if opts.get("complete"):
        # The options themselves: the flags that open a line of the help
        # ("  -h, --help", "  --swap STAGE@..."), not those its texts mention.
        options = set(re.findall(r"^\s+(?:-\w,?\s+)?(--[a-z][a-z0-9-]*)", p.stdout + p.stderr, re.M))
        missing = sorted(options - shown - {"--help"})
        if missing:
            problems.append("%s --help has %s, the synopsis does not" % (program, " ".join(missing)))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--domain-offset", type=int, default=8,
                    help="the DDS domain is $STANCE_TEST_DOMAIN_BASE (40) + this, as for the integration tests")
    ap.add_argument("--only", help="one Markdown file (relative to --source)")
    ap.add_argument("--list", action="store_true", help="list the command blocks and their marks, run nothing")
    a = ap.parse_args()
    source = os.path.abspath(a.source)
    base = os.environ.get("STANCE_TEST_DOMAIN_BASE") or "40"
    if not base.isdigit() or not 0 <= int(base) + a.domain_offset <= 232:
        print("check_docs: STANCE_TEST_DOMAIN_BASE=%s: not a domain base" % base, file=sys.stderr)
        return 2
    a.domain = int(base) + a.domain_offset
    files = []
    for entry in ([a.only] if a.only else DOC_FILES):
        full = os.path.join(source, entry)
        if os.path.isdir(full):
            files += sorted(os.path.join(entry, f) for f in os.listdir(full) if f.endswith(".md"))
        elif os.path.isfile(full):
            files.append(entry)
        else:
            print("check_docs: %s: no such file" % full, file=sys.stderr)
            return 2
    env = environment(source, a.build)
    failures, counts = [], {"run": 0, "synopsis": 0, "long": 0, "stand-config": 0, "set-config": 0}
    for rel in files:
        for b in blocks_of(os.path.join(source, rel), rel):
            if b.mark is None:
                if COMMAND_START.match(b.first_command()) and not re.search("[─│▶]", b.text):
                    failures.append("%s: a command block without a <!-- check ... --> mark" % b.where)
                continue
            try:
                opts = parse_mark(b.mark)
            except ValueError as e:
                failures.append("%s: the mark: %s" % (b.where, e))
                continue
            counts[opts["kind"]] += 1
            if a.list:
                print("%s  %-8s %s" % (b.where, opts["kind"], b.first_command()[:90]))
                continue
            if opts["kind"] == "long":
                print("docs: %s  not run (%s): %s" % (b.where, opts["why"], b.first_command()[:80]))
                continue
            if opts["kind"] == "synopsis":
                problems, seconds = check_synopsis(b, opts, source, a.build, env), 0.0
            elif opts["kind"] in ("stand-config", "set-config"):
                t0 = time.monotonic()
                check = check_stand_config if opts["kind"] == "stand-config" else check_set_config
                problems = check(b, source, a.build, env)
                seconds = time.monotonic() - t0
            else:
                problems, seconds = run_block(b, opts, source, a.build, a.domain, env)
            verdict = "ok  " if not problems else "FAIL"
            print("docs: %s %s (%.1f s): %s" % (verdict, b.where, seconds, b.first_command()[:80]))
            failures += ["%s: %s" % (b.where, p) for p in problems]
            sys.stdout.flush()
    print("docs: %d blocks run, %d synopses checked, %d robot configs stood, %d set configs "
          "dry-run, %d long ones marked and not run; %d failure(s)" % (
              counts["run"], counts["synopsis"], counts["stand-config"], counts["set-config"],
              counts["long"], len(failures)))
    for f in failures:
        print("docs: FAIL %s" % f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
