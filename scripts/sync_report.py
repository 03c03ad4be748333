#!/usr/bin/env python3
"""Copy the accuracy report's tables into the docs that show them.

`impact report accuracy` writes benches/report/report.md; docs/accuracy.md (sections 1 and
2), docs/bvh-volumes.md (5) and docs/space-decomposition.md (6) show its tables verbatim
between markers

    <!-- report:<section> -->
    ...
    <!-- /report:<section> -->

where <section> is the number of a `## N.` heading of the report; the first table under
that heading is copied. Run after regenerating the report:

    cargo run --release --bin impact -- report accuracy && python3 scripts/sync_report.py
"""
import re
import sys
from pathlib import Path

root = Path(__file__).resolve().parent.parent
report = (root / "benches/report/report.md").read_text()
DOCS = ["docs/accuracy.md", "docs/bvh-volumes.md", "docs/space-decomposition.md"]


def first_table(section: str) -> str:
    m = re.search(rf"^## {section}\. .*?$", report, re.M)
    if not m:
        sys.exit(f"report has no section {section}")
    rest = report[m.end():]
    lines, started = [], False
    for line in rest.splitlines():
        if line.startswith("|"):
            started = True
            lines.append(line)
        elif started:
            break
        elif line.startswith("## "):
            break
    if not lines:
        sys.exit(f"report section {section} has no table")
    return "\n".join(lines)


def replace(name: str, text: str) -> str:
    def sub(m: re.Match) -> str:
        section = m.group(1)
        return f"<!-- report:{section} -->\n{first_table(section)}\n<!-- /report:{section} -->"

    new, n = re.subn(r"<!-- report:(\d+) -->.*?<!-- /report:\1 -->", sub, text, flags=re.S)
    if n == 0:
        sys.exit(f"{name} has no <!-- report:N --> markers")
    return new


for name in DOCS:
    path = root / name
    path.write_text(replace(name, path.read_text()))
    print(f"{name}: tables synced from benches/report/report.md")
