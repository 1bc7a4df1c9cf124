#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Compares the reference's figures with StarAcc's `analyze --json` for the same data.

    compare.py REFERENCE.json STARACC.json [--tolerance 1e-6]

Every number the reference reports must be in StarAcc's output under the same path
and agree to the relative tolerance (relative to 1e-3 where the figure is smaller). Prints the number of
figures compared and the largest difference; exits 1 on a figure missing or apart.

One deliberate difference (issue #30, docs/methods.md "Uncertainty"): where METHODS
§7 step 9 clips a negative variance of the per-unit split to 0, StarAcc reports no
figure (null) and names the axis in relative.per_unit_unfit. Such an axis agrees when
the reference has 0 there and StarAcc names it; it is counted apart.
"""
import argparse
import json
import sys


def leaves(node, path=""):
    if isinstance(node, dict):
        for key, value in node.items():
            yield from leaves(value, f"{path}.{key}" if path else key)
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield path, float(node)


def lookup(node, path):
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("reference")
    p.add_argument("staracc")
    p.add_argument("--tolerance", type=float, default=1e-6)
    args = p.parse_args()
    with open(args.reference) as f:
        reference = json.load(f)
    with open(args.staracc) as f:
        staracc = json.load(f)
    compared, worst, worst_path, failures = 0, 0.0, "", []
    unfit = set(lookup(staracc, "relative.per_unit_unfit") or [])
    unfit_agreed = 0
    for path, expected in leaves(reference):
        got = lookup(staracc, path)
        parts = path.split(".")
        if (got is None and expected == 0.0 and len(parts) == 4
                and parts[:2] == ["relative", "per_unit"] and f"{parts[2]} {parts[3]}" in unfit):
            unfit_agreed += 1
            continue
        if not isinstance(got, (int, float)):
            failures.append(f"{path}: reference {expected!r}, StarAcc has {got!r}")
            continue
        compared += 1
        difference = abs(got - expected) / max(abs(expected), 1e-3)
        if difference > worst:
            worst, worst_path = difference, path
        if difference > args.tolerance:
            failures.append(f"{path}: reference {expected!r}, StarAcc {got!r} "
                            f"(relative difference {difference:.2e})")
    print(f"compare: {compared} figures, largest relative difference {worst:.2e}"
          + (f" ({worst_path})" if worst_path else "")
          + (f"; {unfit_agreed} split axis(es) the reference clips to 0 and StarAcc names unfit"
             if unfit_agreed else ""))
    for line in failures:
        print(f"compare: {line}", file=sys.stderr)
    return 1 if failures or compared == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
