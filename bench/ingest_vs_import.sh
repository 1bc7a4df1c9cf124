#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Ingest into SQLite end to end, against the sqlite3 shell's .import of the same number
# of equivalent rows from CSV on the same machine (issue 3: ingest at least as fast).
#
#   cmake --workflow --preset release && bench/ingest_vs_import.sh [ORBITS]
set -euo pipefail
cd "$(dirname "$0")/.."
orbits=${1:-15}
staracc=./build/staracc
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$staracc" simulate --orbits "$orbits" --seed 1 --out "$work/day.cadu" 2>/dev/null
bytes=$(stat -c %s "$work/day.cadu")

start=$(date +%s.%N)
"$staracc" ingest --db "$work/ingest.db" "$work/day.cadu" > "$work/summary.json" 2>/dev/null
end=$(date +%s.%N)
rows=$(python3 -c "import json;print(sum(s['stored'] for s in json.load(open('$work/summary.json'))['sources']))")
ingest_s=$(python3 -c "print($end - $start)")

# The same rows as CSV, into a table of the same shape (a WITHOUT ROWID attitude table
# with its primary key), by the sqlite3 shell in one transaction.
python3 - "$rows" > "$work/rows.csv" <<'PY'
import sys
n = int(sys.argv[1])
t = 1767225600.0
for i in range(n):
    print(f"{i % 2 + 1},{t + i * 0.5!r},0.5000000037252903,-0.49999999627470970,0.5,0.5,1,2,1")
PY
cat > "$work/import.sql" <<SQL
PRAGMA journal_mode=WAL;
PRAGMA synchronous=NORMAL;
CREATE TABLE attitude_sample (unit_id INTEGER NOT NULL, time REAL NOT NULL, q0 REAL NOT NULL,
  q1 REAL NOT NULL, q2 REAL NOT NULL, q3 REAL NOT NULL, valid INTEGER NOT NULL, mode INTEGER NOT NULL,
  source_id INTEGER, PRIMARY KEY (unit_id, time)) WITHOUT ROWID;
.mode csv
.import $work/rows.csv attitude_sample
SQL
start=$(date +%s.%N)
sqlite3 "$work/import.db" < "$work/import.sql" > /dev/null
end=$(date +%s.%N)
import_s=$(python3 -c "print($end - $start)")

python3 - <<PY
rows, bytes = $rows, $bytes
ingest_s, import_s = $ingest_s, $import_s
print(f"archive: {bytes/1e6:.1f} MB, {rows} samples stored")
print(f"staracc ingest : {ingest_s:.3f} s  {rows/ingest_s/1e6:.2f} M rows/s  {bytes/ingest_s/1e6:.1f} MB/s (decode + store)")
print(f"sqlite3 .import: {import_s:.3f} s  {rows/import_s/1e6:.2f} M rows/s  (same number of rows from CSV)")
print(f"ratio ingest/import rate: {import_s/ingest_s:.2f}")
PY
