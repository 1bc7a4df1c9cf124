#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Every method on a stored day, StarAcc against the numpy/scipy reference
# (bench/reference/methods_reference.py), whole process, side by side in one run:
# the figures of the two must agree, then each is timed (median of its runs).
#
#   cmake --workflow --preset release && bench/reference_day.sh [ORBITS] [RUNS]
#
# ORBITS (default 15, a day) of simulated PuJiang-1 downlink are ingested into a
# temporary store; RUNS (default 7) runs of `staracc analyze --db` and 3 of the
# reference are timed, alternating, after one untimed run of each. Needs Debian's
# python3-numpy and python3-scipy (deploy/install-deps.sh installs them).
set -euo pipefail
cd "$(dirname "$0")/.."
orbits=${1:-15}
runs=${2:-7}
staracc=${STARACC:-./build/staracc}
python=/usr/bin/python3  # Debian's, where python3-scipy is installed
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$staracc" simulate --orbits "$orbits" --seed 1 --out "$work/day.cadu" > /dev/null 2>&1
"$staracc" ingest --db "$work/day.db" "$work/day.cadu" > /dev/null 2>&1

run_staracc() { "$staracc" analyze --db "$work/day.db" --json > "$work/staracc.json"; }
run_reference() { "$python" bench/reference/methods_reference.py "$work/day.db" > "$work/reference.json"; }
seconds() {  # the wall time of one call of "$@", in seconds
  local t0 t1
  t0=$(date +%s.%N)
  "$@"
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

run_staracc
run_reference
"$python" bench/reference/compare.py "$work/reference.json" "$work/staracc.json"

: > "$work/t_staracc"
: > "$work/t_reference"
for ((i = 0; i < runs; ++i)); do
  seconds run_staracc >> "$work/t_staracc"
  if ((i < 3)); then seconds run_reference >> "$work/t_reference"; fi
done
s=$(median < "$work/t_staracc")
r=$(median < "$work/t_reference")
printf 'reference_day: %s orbits; staracc analyze --db %.3f s (median of %d), numpy/scipy reference %.2f s (median of 3): %.0fx\n' \
  "$orbits" "$s" "$runs" "$r" "$(awk -v r="$r" -v s="$s" 'BEGIN { print r / s }')"
