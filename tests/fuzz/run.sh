#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Runs every libFuzzer target of build-asan/ for a bounded time each (CI: about a
# minute) from its committed seeds plus seeds the simulator makes, one per core at a
# time, and fails on any finding. A finding is left in build-asan/findings/<target>/; copy it into
# tests/fuzz/regressions/<target>/ with the fix, and it is replayed by every test run.
#
#   tests/fuzz/run.sh [SECONDS_EACH]        (default 60)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-60}"
build="$PWD/build-asan"
bin="$build/tests/fuzz"
staracc=""
for b in build/staracc build-dev/staracc; do [ -x "$b" ] && staracc="$b" && break; done

corpus="$build/corpus"
findings="$build/findings"
rm -rf "$corpus" "$findings"
for t in decoder mission csv config query request http blocks; do
  mkdir -p "$corpus/$t" "$findings/$t"
  cp tests/fuzz/seeds/$t/* "$corpus/$t/" 2>/dev/null || true
done
# Seeds from the simulator: a short archive with every fault, and its CSV files.
if [ -n "$staracc" ]; then
  tmp=$(mktemp -d)
  "$staracc" simulate --orbits 0.02 --faults --seed 5 --out "$tmp/a.cadu" >/dev/null 2>&1 ||
    { echo "run.sh: $staracc simulate failed: no simulated seeds" >&2; exit 1; }
  { printf '\x00\x40'; head -c 60000 "$tmp/a.cadu"; } > "$corpus/decoder/sim.cadu"
  "$staracc" simulate --orbits 0.005 --seed 6 --create-dirs --csv-dir "$tmp/csv" >/dev/null 2>&1 ||
    { echo "run.sh: $staracc simulate --csv-dir failed: no simulated seeds" >&2; exit 1; }
  head -c 20000 "$tmp/csv/samples.csv" > "$corpus/csv/sim-samples.csv"
  head -c 20000 "$tmp/csv/dual.csv" > "$corpus/csv/sim-dual.csv"
  rm -rf "$tmp"
fi

# The targets run side by side, one per core (FUZZ_JOBS; each still fuzzes for the
# full time on a core of its own), and report in a fixed order once all are done.
targets="decoder mission csv config query request http blocks"
jobs="${FUZZ_JOBS:-$(nproc)}"
for t in $targets; do
  if [ ! -x "$bin/fuzz_$t" ]; then
    echo "fuzz_$t: not built; run cmake --preset asan && cmake --build --preset asan first"
    exit 2
  fi
done
fuzz_one() {
  local t=$1
  # -rss_limit_mb: a 2-core, 24 GiB machine; -timeout: one input may take 10 s at most.
  if (cd "$findings/$t" && "$bin/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="./" "$corpus/$t" > "$findings/$t.log" 2>&1); then
    echo ok > "$findings/$t.status"
  else
    echo finding > "$findings/$t.status"
  fi
}
echo "== fuzzing $targets for ${seconds}s each, $jobs at a time"
running=0
for t in $targets; do
  fuzz_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait

status=0
for t in $targets; do
  echo "== fuzz_$t for ${seconds}s"
  if [ "$(cat "$findings/$t.status" 2>/dev/null)" != ok ]; then
    echo "fuzz_$t: FINDING (build-asan/findings/$t/):"
    tail -40 "$findings/$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$findings/$t.log" | tail -2 || true
  fi
done
exit $status
