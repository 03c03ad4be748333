#!/usr/bin/env python3
"""Copy the accuracy report's main tables into docs/accuracy.md.

`impact report accuracy` writes benches/report/report.md; docs/accuracy.md shows two of its
tables verbatim between markers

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
readme_path = root / "docs/accuracy.md"
readme = readme_path.read_text()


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


def replace(text: str) -> str:
    def sub(m: re.Match) -> str:
        section = m.group(1)
        return f"<!-- report:{section} -->\n{first_table(section)}\n<!-- /report:{section} -->"

    new, n = re.subn(r"<!-- report:(\d+) -->.*?<!-- /report:\1 -->", sub, text, flags=re.S)
    if n == 0:
        sys.exit("docs/accuracy.md has no <!-- report:N --> markers")
    return new


readme_path.write_text(replace(readme))
print("docs/accuracy.md tables synced from benches/report/report.md")
