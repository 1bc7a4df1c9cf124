#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# What a build answers on one stored day, for comparing two builds byte for byte (a
# refactoring must not change an answer; docs/architecture.md). Feeds the daemon two
# simulated passes (7 orbits, the CCD's noise 2.5 times from orbit 4 on, so that
# alerts open; a gap of two orbits between the passes), with every figure rule on,
# waits for every orbit's job, then saves the answers of the orbit list (JSON, CSV),
# each orbit, the latest, every trend of every figure, unit and axis, the figures,
# the alerts, their rules, the jobs and the figures' /metrics lines; `staracc process
# --json` and `staracc analyze` (table and JSON) over the same store. Times of the
# wall clock (when a job ran, how long it took, when an alert opened) are blanked.
#
#   bench/api_snapshot.sh BUILD_A/staracc /tmp/a
#   bench/api_snapshot.sh BUILD_B/staracc /tmp/b
#   diff -r /tmp/a /tmp/b && echo identical
set -euo pipefail
staracc=$(realpath "${1:?usage: api_snapshot.sh STARACC OUT_DIR [PORT]}")
out=${2:?usage: api_snapshot.sh STARACC OUT_DIR [PORT]}
port=${3:-18090}
work=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT
pid=
rm -rf "$out" && mkdir -p "$out"
t0=$SECONDS

"$staracc" simulate --orbits 4 --seed 3 --out "$work/pass1.cadu" > /dev/null
"$staracc" simulate --orbits 3 --seed 4 --start $((1767225600 + 6 * 5700)) --noise CCD=2.5@1 \
  --out "$work/pass2.cadu" > /dev/null
cat > "$work/staracc.json" <<JSON
{"db": "$work/staracc.db", "listen": "127.0.0.1:$port", "drop_dir": "$work/drop",
 "create_dirs": true, "drop_settle_s": 0, "settle_s": 0,
 "alerts": {"rules": {"nea_detrended": {"enabled": true}, "full_band": {"enabled": true}}}}
JSON
"$staracc" serve --config "$work/staracc.json" > "$work/serve.log" 2>&1 < /dev/null &
pid=$!
for _ in $(seq 100); do curl -sf "127.0.0.1:$port/healthz" > /dev/null && break; sleep 0.1; done
for pass in pass1 pass2; do
  cp "$work/$pass.cadu" "$work/drop/$pass.cadu.tmp" && mv "$work/drop/$pass.cadu.tmp" "$work/drop/$pass.cadu"
  # One pass after the other, so that the alerts see the orbits in the same order.
  for _ in $(seq 600); do [ -e "$work/drop/done/$pass.cadu" ] && break; sleep 0.1; done
done
api() { curl -sf "127.0.0.1:$port$1"; }
for _ in $(seq 1200); do
  done_jobs=$(api "/api/v1/jobs?state=done" | python3 -c "import json,sys; print(len(json.load(sys.stdin)['jobs']))")
  [ "$done_jobs" -ge 7 ] && break
  sleep 0.25
done
[ "$done_jobs" -ge 7 ] || { echo "api_snapshot: only $done_jobs of 7 jobs done"; cat "$work/serve.log"; exit 1; }
echo "api_snapshot: 7 orbits done in $((SECONDS - t0)) s; saving the answers"

save() { api "$2" > "$out/$1"; }
save orbits.json "/api/v1/orbits?limit=100"
save orbits-desc.json "/api/v1/orbits?limit=3&order=desc"
save orbits.csv "/api/v1/orbits?limit=100&format=csv"
save latest.json "/api/v1/orbits/latest"
ids=$(python3 -c "import json,sys; print(' '.join(str(o['id']) for o in json.load(open(sys.argv[1]))['orbits'] if 'id' in o))" "$out/orbits.json")
for id in $ids; do save "orbit-$id.json" "/api/v1/orbits/@$id"; done
for figure in nea nea_white nea_detrended total lsfe full_band; do
  for unit in APS CCD; do
    for axis in x y z; do
      save "trend-$figure-$unit-$axis.json" "/api/v1/trends?figure=$figure&unit=$unit&axis=$axis"
    done
  done
  save "trend-$figure-CCD-z-day.csv" "/api/v1/trends?figure=$figure&unit=CCD&axis=z&bucket=day&format=csv"
done
for axis in x y z; do save "trend-relative-$axis.json" "/api/v1/trends?figure=relative&axis=$axis"; done
for figure in angle_aligned angle_raw; do save "trend-$figure.json" "/api/v1/trends?figure=$figure"; done
curl -s "127.0.0.1:$port/api/v1/trends?figure=sharpness" > "$out/trend-unknown.json"
save alerts.json "/api/v1/alerts?limit=1000"
save alert-rules.json "/api/v1/alert-rules"
save jobs.json "/api/v1/jobs"
for id in $(python3 -c "import json,sys; print(' '.join(str(a['id']) for a in json.load(open(sys.argv[1]))['alerts']))" "$out/alerts.json"); do
  save "alert-$id.json" "/api/v1/alerts/$id"
done
api /metrics | grep -E '^(# (HELP|TYPE) )?staracc_(orbit_|last_orbit_)' > "$out/metrics.txt"
kill "$pid"
wait "$pid" 2>/dev/null || true
pid=
"$staracc" process --db "$work/staracc.db" --json > "$out/process.json"
"$staracc" process --db "$work/staracc.db" | sed -E 's/[0-9]+ job\(s\) run/N job(s) run/' > "$out/process.txt"
"$staracc" analyze --db "$work/staracc.db" --from 2026-01-01T06:00:00Z --to 2026-01-01T07:30:00Z > "$out/analyze.txt"
"$staracc" analyze --db "$work/staracc.db" --from 2026-01-01T06:00:00Z --to 2026-01-01T07:30:00Z --json > "$out/analyze.json"

# The wall clock's times and durations are not answers of the data.
python3 - "$out" <<'PY'
import json, os, re, sys
clock = {"queued_at", "started_at", "finished_at", "duration_s", "time", "first_time", "last_time",
         "opened_at", "cleared_at", "acknowledged_at", "shelved_until", "updated_at", "at"}
def blank(v):
    if isinstance(v, dict):
        return {k: ("<clock>" if k in clock else blank(x)) for k, x in v.items()}
    if isinstance(v, list):
        return [blank(x) for x in v]
    return v
for name in sorted(os.listdir(sys.argv[1])):
    path = os.path.join(sys.argv[1], name)
    if not name.endswith(".json"):
        continue
    text = open(path).read()
    try:
        data = json.loads(text)
    except ValueError:
        continue
    # Key order and spacing as the build wrote them; only the clock's values change.
    out = re.sub(r'"(%s)":("[^"]*"|[-0-9.eE+]+|null)' % "|".join(clock), r'"\1":"<clock>"', text)
    open(path, "w").write(out)
PY
echo "api_snapshot: $(ls "$out" | wc -l) answers in $out ($((SECONDS - t0)) s)"
