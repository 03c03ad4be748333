#!/usr/bin/env python3
"""Turn criterion results into the markdown tables of docs/performance.md.

Usage: python3 scripts/bench_table.py PREFIX... [--per N]

For every criterion group whose name starts with one of the PREFIXes (e.g. `overlap`,
`ray`, `contact`, `broad`, `step`), prints one row: the group, the median time of each
function, and the ratio of the peer (parry3d or rapier3d) to `impact` (> 1 means impact is
faster). Times are per element when the group declared a throughput (ns per test), else
per iteration. Reads target/criterion/<group>/<function>/new/{estimates,benchmark}.json.
"""
import json
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "target", "criterion")
PEERS = ("parry3d", "rapier3d")


def load(path):
    with open(path) as f:
        return json.load(f)


def fmt(ns):
    if ns >= 1e6:
        return f"{ns / 1e6:.2f} ms"
    if ns >= 1e3:
        return f"{ns / 1e3:.2f} µs"
    return f"{ns:.1f} ns"


def main(argv):
    prefixes = [a for a in argv if not a.startswith("--")]
    rows = {}
    for dirpath, _dirs, files in os.walk(ROOT):
        if "benchmark.json" not in files or os.path.basename(dirpath) != "new":
            continue
        meta = load(os.path.join(dirpath, "benchmark.json"))
        group, function = meta["group_id"], meta["function_id"]
        if not any(group.startswith(p) for p in prefixes):
            continue
        est = load(os.path.join(dirpath, "estimates.json"))
        ns = est["median"]["point_estimate"]
        tp = meta.get("throughput") or {}
        per = tp.get("Elements") or tp.get("Bytes") or 1
        rows.setdefault(group, {})[function] = ns / per
    if not rows:
        print("no criterion results for", prefixes, "under", ROOT, file=sys.stderr)
        return 1
    functions = sorted({f for r in rows.values() for f in r}, key=lambda f: (f in PEERS, f != "impact", f))
    peer = next((p for p in PEERS if p in functions), None)
    head = ["group"] + functions + ([f"{peer} / impact"] if peer else [])
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for group in sorted(rows):
        r = rows[group]
        cells = [group] + [fmt(r[f]) if f in r else "–" for f in functions]
        if peer:
            cells.append(f"{r[peer] / r['impact']:.1f}×" if peer in r and "impact" in r else "–")
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
