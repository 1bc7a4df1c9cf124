#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""docs/architecture.md's module table against the code: every public header of a
module (lib/M/include/staracc/M/*.hpp) is named in the row of its module (or of a
module that lives in the same directory, as mission_methods in lib/mission), and every
header a row names with its .hpp is one of that module's. Run by ctest
(architecture_doc); prints what differs and fails when anything does.

  tests/docs/architecture_headers.py [SOURCE_DIR]
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parents[2])
doc = (root / "docs" / "architecture.md").read_text()
rows = {}
for line in doc.splitlines():
    cells = [c.strip() for c in line.split("|")]
    if len(cells) >= 5 and cells[1] and cells[2].startswith("`staracc::"):
        rows[cells[1]] = cells[3]

problems = []
for include in sorted((root / "lib").glob("*/include/staracc/*")):
    module = include.name
    headers = sorted(p.name for p in include.rglob("*.hpp"))
    # The rows of the module and of those that live in its directory.
    text = " ".join(v for k, v in rows.items() if k == module or k.startswith(module + "_"))
    if not text:
        problems.append(f"{module}: no row in docs/architecture.md's module table")
        continue
    for h in headers:
        stem = h[: -len(".hpp")]
        if not re.search(r"(?<![\w/])%s(\.hpp)?(?!\w)" % re.escape(stem), text):
            problems.append(f"{module}: {h} is not named in its row")
    named = set(re.findall(r"([\w/]+)\.hpp", text))
    for n in sorted(named):
        base = n.split("/")[-1]
        if base + ".hpp" not in headers and not any(h.startswith(base) for h in headers):
            problems.append(f"{module}: its row names {n}.hpp, which it does not have")

for p in problems:
    print("architecture.md:", p)
print(f"architecture_headers: {len(rows)} modules, {len(problems)} difference(s)")
sys.exit(1 if problems else 0)
