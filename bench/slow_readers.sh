#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Slow readers on loopback (issue 28): N connections (default 1000) each ask for a
# page of 10,000 samples as CSV (about 1.5 MB) and never read the answer. The daemon's
# memory must stay bounded (answers held over all connections are capped) and
# /healthz must stay fast. Prints the daemon's peak RSS while they are held, its RSS
# after they close, and /healthz's slowest time of 20; fails past 256 MB or 100 ms.
#
#   bench/slow_readers.sh [CONNECTIONS] [STARACC]
set -euo pipefail
cd "$(dirname "$0")/.."
connections=${1:-1000}
staracc=${2:-}
for b in build/staracc build-dev/staracc; do [ -n "$staracc" ] || { [ -x "$b" ] && staracc=$b; }; done
[ -x "$staracc" ] || { echo "slow_readers: build staracc first" >&2; exit 2; }
work=$(mktemp -d /tmp/staracc-slow.XXXXXX)
pid=""
trap '[ -z "$pid" ] || kill "$pid" 2> /dev/null; rm -rf "$work"' EXIT
ulimit -n 8192 2> /dev/null || ulimit -n "$(ulimit -Hn)"

"$staracc" simulate --orbits 1 --seed 3 --out "$work/pass.cadu" > /dev/null
"$staracc" ingest --db "$work/s.db" "$work/pass.cadu" > /dev/null
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
"$staracc" serve --db "$work/s.db" --listen "127.0.0.1:$port" --log-level warning 2> "$work/serve.log" &
pid=$!
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/healthz" > /dev/null && break; sleep 0.1; done
rss() { awk '/VmRSS/ {print int($2 / 1024)}' "/proc/$pid/status"; }
echo "slow_readers: daemon up, RSS $(rss) MB; $connections connections that never read"

python3 - "$port" "$connections" "$pid" << 'EOF'
import socket, subprocess, sys, time
port, n, pid = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
request = (b"GET /api/v1/units/APS/samples?format=csv&limit=10000 HTTP/1.1\r\n"
           b"Host: x\r\n\r\n")
def rss():
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS"):
            return int(line.split()[1]) // 1024
held = []
for _ in range(n):
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # takes little off the daemon
    s.connect(("127.0.0.1", port))
    s.sendall(request)
    held.append(s)
# Once the flood is in (each request answered or refused; none read), /healthz is
# asked every half second for 15 s while the connections stay open.
time.sleep(1)
peak, slowest, answered, times = 0, 0.0, {}, []
deadline = time.time() + 15
while time.time() < deadline:
    peak = max(peak, rss())
    # curl's own time from its connect to the last byte (not its process start).
    out = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code} %{time_total}",
                          "-m", "5", f"http://127.0.0.1:{port}/healthz"],
                         capture_output=True, text=True)
    code, took = out.stdout.split()
    slowest = max(slowest, float(took))
    times.append(float(took))
    answered[code] = answered.get(code, 0) + 1
    time.sleep(0.5)
# How the held requests were answered: the first status line of what each received.
statuses = {}
for s in held:
    s.settimeout(0.2)
    try:
        first = s.recv(64).split(b"\r\n")[0].decode(errors="replace")
    except OSError:
        first = "(nothing)"
    statuses[first] = statuses.get(first, 0) + 1
    s.close()
time.sleep(2)
after = rss()
times.sort()
print(f"slow_readers: peak RSS {peak} MB while held, {after} MB after they closed; "
      f"/healthz median {times[len(times) // 2] * 1000:.1f} ms, slowest {slowest * 1000:.1f} ms "
      f"of {sum(answered.values())} ({answered})")
print(f"slow_readers: the held requests saw {statuses}")
bad = []
if peak >= 256: bad.append(f"peak RSS {peak} MB >= 256")
if slowest >= 0.1: bad.append(f"/healthz took {slowest * 1000:.0f} ms >= 100")
if set(answered) != {"200"}: bad.append(f"/healthz answered {answered}")
if bad:
    print("slow_readers: FAILED: " + "; ".join(bad))
    sys.exit(1)
EOF
