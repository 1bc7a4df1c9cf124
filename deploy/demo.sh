#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The main job: starts the daemon on the embedded SQLite default (./staracc.db), feeds
# it two simulated days of PuJiang-1 downlink through its drop directory (a healthy
# day, then a day on which the CCD's noise doubles from orbit 23 on), waits for the
# orbit jobs, prints each orbit's headline figures, the alerts and where to look. The
# daemon keeps running; stop it with: kill "$(cat build/demo/staracc.pid)"
set -euo pipefail
cd "$(dirname "$0")/.."
staracc=${STARACC:-./build/staracc}  # STARACC: another build's binary
port=${STARACC_DEMO_PORT:-8080}
demo=build/demo
mkdir -p "$demo/drop"
if [ -f "$demo/staracc.pid" ] && kill -0 "$(cat "$demo/staracc.pid")" 2>/dev/null; then
  kill "$(cat "$demo/staracc.pid")"; sleep 1
fi

# 15 orbits a day (95 min each) from 2026-01-01T00:00:00Z; the second day continues
# the orbit count, its CCD degrading from orbit 23 on.
"$staracc" simulate --orbits 15 --seed 1 --out "$demo/day1.cadu" > /dev/null
"$staracc" simulate --orbits 15 --seed 2 --start $((1767225600 + 15 * 5700)) --noise CCD=2@23 \
  --out "$demo/day2.cadu" > /dev/null
"$staracc" serve --db staracc.db --listen "127.0.0.1:$port" --drop-dir "$demo/drop" --create-dirs --drop-settle 0 --settle 0 \
  > "$demo/serve.log" 2>&1 < /dev/null &
echo $! > "$demo/staracc.pid"
for _ in $(seq 100); do curl -sf "127.0.0.1:$port/healthz" >/dev/null && break; sleep 0.1; done
curl -sf "127.0.0.1:$port/healthz" >/dev/null || { echo "demo: the daemon did not start:"; cat "$demo/serve.log"; exit 1; }

# Dropped as .tmp and renamed, as a station's archive copy would be.
for day in day1 day2; do
  cp "$demo/$day.cadu" "$demo/drop/$day.cadu.tmp" && mv "$demo/drop/$day.cadu.tmp" "$demo/drop/$day.cadu"
done
echo "demo: fed two simulated days (30 orbits) to the daemon; waiting for the orbit jobs ..."
for _ in $(seq 900); do
  done_jobs=$(curl -s "127.0.0.1:$port/api/v1/jobs?state=done" | python3 -c "import json,sys; print(len(json.load(sys.stdin)['jobs']))")
  [ "$done_jobs" -ge 30 ] && break  # every orbit: the last one closed by the clock
  sleep 0.2
done

curl -s "127.0.0.1:$port/api/v1/orbits?limit=100" > "$demo/orbits.json"
python3 - "$demo/orbits.json" <<'PY'
import json, sys
orbits = json.load(open(sys.argv[1]))["orbits"]
print("Each orbit's noise equivalent angle per axis and aligned inter-boresight angle, 3 sigma, arcsec:")
print(f"{'orbit':>5}  {'start':24}  {'job':7}  {'APS NEA x y z':>23}  {'CCD NEA x y z':>23}  {'angle':>7}")
for o in orbits:
    if "gap" in o:  # orbits not received
        g = o["gap"]
        print(f"{'':>5}  {g['missing_orbits']} orbit(s) missing from {g['from']} to {g['to']}")
        continue
    h = o.get("headline") or {}
    def nea(unit):
        n = (h.get(unit) or {}).get("nea") or {}
        return " ".join(f"{n[a]:7.2f}" if isinstance(n.get(a), (int, float)) else "      -" for a in "xyz")
    a = (h.get("angle_aligned_3sigma") or {}).get("value")
    state = (o.get("job") or {}).get("state", "open")
    angle = f"{a:7.2f}" if isinstance(a, (int, float)) else "      -"
    print(f"{o['number']:>5}  {o['start']:24}  {state:7}  {nea('APS'):>23}  {nea('CCD'):>23}  {angle}")
PY
curl -s "127.0.0.1:$port/api/v1/alerts?state=active&limit=1000" > "$demo/alerts.json"
python3 - "$demo/alerts.json" <<'PY'
import json, sys
alerts = json.load(open(sys.argv[1]))["alerts"]
print(f"\n{len(alerts)} alert(s) open against the ICD specifications (docs/alerts.md):")
for a in sorted(alerts, key=lambda a: (a["subject"], a["rule"])):
    print(f"  {a['id']:>3}  {a['severity']:8}  {a['subject']:8}  {a['rule']:12}  last {a['last_value']:8.2f}  "
          f"limit {a['limit']:6.2f}  since orbit {a['first_orbit']}")
PY
cat <<TXT

The daemon is running (pid $(cat "$demo/staracc.pid"), database ./staracc.db, log $demo/serve.log).
Open the console in a browser:  http://127.0.0.1:$port/   (docs/console.md)
The CCD's noise doubles from orbit 23 on: its NEA is over the limit from there, and its
alerts open at orbit 24, the second orbit out (persistence 2, docs/alerts.md):
  http://127.0.0.1:$port/orbits/23
Or ask the API:
  curl -s 127.0.0.1:$port/api/v1/orbits            orbits and headline figures
  curl -s 127.0.0.1:$port/api/v1/orbits/1          one orbit's full result
  curl -s 127.0.0.1:$port/api/v1/alerts            alerts; /api/v1/alerts/ID for one with its history
  curl -s 127.0.0.1:$port/api/v1/links             link counters
  curl -s 127.0.0.1:$port/metrics                  Prometheus metrics
  curl -s 127.0.0.1:$port/api/v1/openapi.json      the API
Stop it with: kill \$(cat $demo/staracc.pid)
TXT
