#!/usr/bin/env python3
"""architecture.layers: every target of components/ and simulator/ reaches
(links, directly or through what it links) and includes only the libraries
its row of docs/architecture.md's table ("The rule") allows.

  check_layers.py --source DIR --graph BUILD/tests/architecture/link_graph.txt --doc docs/architecture.md
"""
import argparse
import os
import re
import sys

INCLUDE_RE = re.compile(r'^\s*#\s*include\s+"stance/([a-z_]+)/', re.M)
# Header folder (stance/<x>/) -> the libraries its headers belong to, when
# more than stance_<x> (one folder, several libraries) ...
HEADER_OWNERS = {"lcp": {"lcp", "lcp_text"}, "contact": {"contact", "contact_json"},
                 "sim": {"sim", "sim_node"}, "nodes": {"actuation_node", "estimator_node", "phase1_node", "phase2_node"}}
# ... and which of them each such header is (the rest: stance_<x>'s).
HEADER_FILE_OWNER = {"lcp/lcp_text.hpp": "lcp_text", "contact/contact_json.hpp": "contact_json",
                     "sim/sim_node.hpp": "sim_node", "nodes/actuation_node.hpp": "actuation_node",
                     "nodes/estimator_node.hpp": "estimator_node", "nodes/phase1_node.hpp": "phase1_node",
                     "nodes/phase2_node.hpp": "phase2_node"}


def short(target):
    return re.sub(r"^stance(_|::)", "", target)


def read_rule(doc):
    """{target: (folder, set of short names it may use)} from the table under '## The rule'."""
    text = open(doc).read()
    section = text.split("## The rule", 1)
    if len(section) < 2:
        sys.exit("%s: no '## The rule' section" % doc)
    rule = {}
    for line in section[1].splitlines():
        if line.startswith("## "):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or cells[0] in ("target", "") or set(cells[0]) <= set("-"):
            continue
        target, folder, uses = cells
        rule[target] = (folder, {u.strip() for u in uses.split(",") if u.strip()})
    if not rule:
        sys.exit("%s: the rule's table is empty" % doc)
    return rule


def read_graph(path):
    graph = {}
    for line in open(path):
        line = line.rstrip("\n")
        if not line:
            continue
        target, kind, folder, deps, sources = line.split("|")
        graph[target] = {
            "kind": kind, "folder": folder,
            "deps": [short(d) for d in deps.split(";") if d],
            "sources": [s for s in sources.split(";") if s],
        }
    return graph


def reach(graph, target):
    """Short names of the stance libraries `target` links, directly or not."""
    seen, todo = set(), list(graph[target]["deps"])
    while todo:
        d = todo.pop()
        if d in seen:
            continue
        seen.add(d)
        full = "stance_" + d
        if full in graph:
            todo += graph[full]["deps"]
    return seen


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--source", required=True)
    ap.add_argument("--graph", required=True)
    ap.add_argument("--doc", required=True)
    a = ap.parse_args()
    rule = read_rule(a.doc)
    graph = read_graph(a.graph)
    errors = []
    libraries = {t for t, g in graph.items() if g["kind"].endswith("_LIBRARY")}
    for t in sorted(libraries):
        if t not in rule:
            errors.append("%s (%s): a library without a row in %s's rule: add one"
                          % (t, graph[t]["folder"], a.doc))
    for t in sorted(rule):
        if t in libraries and graph[t]["folder"] != rule[t][0]:
            errors.append("%s: in %s, its row says %s" % (t, graph[t]["folder"], rule[t][0]))

    checked = 0
    for t in sorted(graph):
        if t not in rule:
            continue  # a program without a row may use anything
        allowed = rule[t][1]
        own = short(t)
        for d in sorted(reach(graph, t) - allowed - {own}):
            errors.append("%s links %s (through %s); its row allows: %s" % (
                t, d, ", ".join(graph[t]["deps"]) or "nothing", ", ".join(sorted(allowed)) or "nothing"))
        # Includes: the target's sources, and for a library the headers of its folder's include/.
        folder = os.path.join(a.source, graph[t]["folder"])
        files = [s if os.path.isabs(s) else os.path.join(folder, s) for s in graph[t]["sources"]]
        if graph[t]["kind"].endswith("_LIBRARY"):
            inc = os.path.join(folder, "include", "stance")
            if os.path.isdir(inc):
                for x in os.listdir(inc):
                    for root, _, names in os.walk(os.path.join(inc, x)):
                        for n in names:
                            rel = os.path.relpath(os.path.join(root, n), inc)
                            if n.endswith((".hpp", ".h")) and HEADER_FILE_OWNER.get(rel, x) == own:
                                files.append(os.path.join(root, n))
        for f in files:
            if not os.path.isfile(f) or not f.startswith(a.source):
                continue  # generated code
            checked += 1
            for x in sorted(set(INCLUDE_RE.findall(open(f, errors="replace").read()))):
                owners = HEADER_OWNERS.get(x, {x})
                if own in owners or owners & allowed:
                    continue
                errors.append("%s: includes stance/%s/ (%s's row allows: %s)" % (
                    os.path.relpath(f, a.source), x, t, ", ".join(sorted(allowed)) or "nothing"))
    for e in errors:
        print("architecture: " + e)
    print("architecture: %d targets, %d with a rule, %d files' includes checked: %s" % (
        len(graph), len([t for t in graph if t in rule]), checked,
        "ok" if not errors else "%d violations" % len(errors)))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
