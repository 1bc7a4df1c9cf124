#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Peak memory of `staracc ingest` as the archive grows (issue 3: a 1 GB archive under
# 64 MB RSS). Makes distinct simulated archives (different start times) and joins
# them into one file of about SIZE_MB, then reports the ingest's maximum RSS.
#
#   cmake --workflow --preset release && bench/ingest_memory.sh [SIZE_MB]
set -euo pipefail
cd "$(dirname "$0")/.."
size_mb=${1:-1024}
staracc=./build/staracc
work=${WORK:-$(mktemp -d)}
trap 'rm -rf "$work"' EXIT

# 100 orbits are about 80 MB of CADUs.
parts=$(( (size_mb + 79) / 80 ))
for i in $(seq 0 $((parts - 1))); do
  start=$((1767225600 + i * 100 * 5700))
  "$staracc" simulate --orbits 100 --seed $((i + 1)) --start "$start" --out "$work/part$i.cadu" 2>/dev/null
done
cat "$work"/part*.cadu > "$work/big.cadu"
rm -f "$work"/part*.cadu
bytes=$(stat -c %s "$work/big.cadu")

/usr/bin/time -f "%M %e" -o "$work/time.txt" "$staracc" ingest --db "$work/big.db" "$work/big.cadu" > "$work/summary.json" 2>/dev/null
read -r max_kb secs < "$work/time.txt"
python3 - <<PY
import json
s = json.load(open("$work/summary.json"))
rows = sum(x["stored"] for x in s["sources"])
print(f"archive {${bytes}/1e6:.0f} MB, {rows} samples stored in {${secs}:.1f} s ({${bytes}/1e6/${secs}:.1f} MB/s)")
print(f"maximum RSS {${max_kb}/1024:.1f} MB")
PY
