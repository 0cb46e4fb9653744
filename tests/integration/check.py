"""check.py LOGS RC EXPR: evaluates EXPR for lib.sh's check (exit 0 when true).

Names available to EXPR:
  L, S             launch.json and summary.json of LOGS (dicts; {} when missing)
  rc               the launcher's exit code
  logs             the log folder
  stage(name)      launch.json's record of a stage
  log(name)        the text of LOGS/<name>.log
  get(d, "a.b", default)   nested lookup
  counters(name)   the stage's exit counters (the last JSON object in its log)
  switches(name)   summary.json's instance switches of a stage, in order
  ticks_near(tick, width=50)   telemetry.csv rows within width ticks of tick
  rows()           every telemetry.csv row (dicts of strings)
  first_normal()   index of the first telemetry row with a normal command (mode 0), or None
  os, re, json
"""
import csv
import datetime
import math
import json
import os
import re
import sys

logs, rc, expr = sys.argv[1], int(sys.argv[2] or -1), sys.argv[3]


def load(name):
    try:
        with open(os.path.join(logs, name)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


L, S = load("launch.json"), load("summary.json")


def stage(name):
    for s in L.get("stages", []):
        if s["name"] == name:
            return s
    raise KeyError("no stage %s in launch.json" % name)


def log(name):
    try:
        with open(os.path.join(logs, name + ".log"), errors="replace") as f:
            return f.read()
    except OSError:
        return ""


def get(d, path, default=None):
    for k in path.split("."):
        if not isinstance(d, dict) or k not in d:
            return default
        d = d[k]
    return d


def counters(name):
    last = {}
    for line in log(name).splitlines():
        i = line.find("{")
        if i < 0:
            continue
        try:
            obj = json.loads(line[i:])
        except ValueError:
            continue
        if isinstance(obj, dict):
            last = obj
    return last


def switches(name):
    return [x for x in S.get("instance_switches", []) if x["stage"] == name]


def ticks_near(tick, width=50):
    with open(os.path.join(logs, "telemetry.csv")) as f:
        return [r for r in csv.DictReader(f) if abs(int(r["tick"]) - tick) <= width]


def rows():
    with open(os.path.join(logs, "telemetry.csv")) as f:
        return list(csv.DictReader(f))


def first_normal():
    return next((i for i, r in enumerate(rows()) if int(r["mode"]) == 0), None)


try:
    ok = eval(expr)
except Exception as e:  # noqa: BLE001 - any error is a failed check, with its reason
    print("error: %s: %s" % (type(e).__name__, e))
    sys.exit(1)
sys.exit(0 if ok else 1)
