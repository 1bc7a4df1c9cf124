#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The Debian package as an operator meets it: made by CPack from a build directory,
# checked by lintian (no error, no warning), unpacked into a temporary root with
# dpkg-deb -x, and its binary run from a directory outside the checkout with no
# environment pointing anywhere: simulate, ingest with a dictionary found by name,
# process, analyze and a short serve answering /healthz and the console, reloaded by
# SIGHUP, then stopped by SIGTERM.
# The unit is checked with systemd-analyze verify where systemd is installed.
#
#   deploy/package_test.sh BUILD_DIR        (ctest runs it on the dev build)
set -euo pipefail
build=$(cd "$1" && pwd)
work=$(mktemp -d)
server_pid=""
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "package_test: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$work/out" > "$work/cpack.log" 2>&1) ||
  { cat "$work/cpack.log" >&2; fail "cpack failed"; }
deb=$(ls "$work"/out/staracc_*.deb)
echo "package_test: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB"

command -v lintian > /dev/null || fail "lintian is not installed (deploy/install-deps.sh)"
if ! lintian --fail-on error,warning "$deb" > "$work/lintian.log" 2>&1; then
  grep -v 'running with root privileges' "$work/lintian.log" >&2
  fail "lintian found the above"
fi

# What the package must hold, and what the control data must say.
contents=$(dpkg-deb -c "$deb")
for path in ./usr/bin/staracc ./usr/share/staracc/missions/pujiang1.json \
    ./usr/share/staracc/missions/cygnss-nst.json ./lib/systemd/system/staracc.service \
    ./etc/staracc/staracc.json ./usr/lib/sysusers.d/staracc.conf \
    ./usr/lib/tmpfiles.d/staracc.conf ./usr/share/man/man1/staracc.1.gz \
    ./usr/share/doc/staracc/copyright; do
  grep -q " $path\$" <<< "$contents" || fail "the package has no $path"
done
[ "$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles)" = "/etc/staracc/staracc.json" ] ||
  fail "/etc/staracc/staracc.json is not the package's conffile"
dpkg-deb -f "$deb" Depends | grep -q libsqlite3 || fail "Depends names no libsqlite3 (shlibdeps)"

root=$work/root
dpkg-deb -x "$deb" "$root"
bin=$root/usr/bin/staracc
run=$work/run
mkdir "$run"
cd "$run"  # outside the checkout: nothing may be found through the source tree
unset STARACC_MISSION STARACC_DATA_DIR

"$bin" --version | grep -q '^staracc ' || fail "--version"
# The config checks as on an installed system: its /var/lib/staracc (the unit's
# StateDirectory, with drop/ made by the package) put under the unpacked root.
mkdir -p "$root/var/lib/staracc/drop"
sed "s|/var/lib/staracc|$root/var/lib/staracc|g" "$root/etc/staracc/staracc.json" > installed.json
"$bin" check-config installed.json || fail "the packaged config does not check"
# Safe as shipped: every address it listens on is loopback, and it names no link.
settings=$(grep -v '^ *//' "$root/etc/staracc/staracc.json")
grep -Eq '"(tcp_listen|udp_listen)"' <<< "$settings" && fail "the packaged config names a link"
grep -o '"listen": *"[^"]*"' <<< "$settings" | grep -vq '"127\.0\.0\.1:' &&
  fail "the packaged config listens beyond loopback"
grep -q '^d /etc/staracc/private *0700 staracc staracc' "$root/usr/lib/tmpfiles.d/staracc.conf" ||
  fail "no private directory for the tokens file"
"$bin" simulate --orbits 1.2 --out pass.cadu > /dev/null 2>&1 || fail "simulate"
"$bin" ingest --db store.db --mission pujiang1 pass.cadu > ingest.log 2>&1 ||
  { cat ingest.log >&2; fail "ingest with the dictionary found by name"; }
"$bin" process --db store.db > process.log 2>&1 || { cat process.log >&2; fail "process"; }
grep -q 'orbit' process.log || fail "process reported no orbit"
"$bin" analyze --db store.db --json > analyze.json || fail "analyze"
grep -q '"nea"' analyze.json || fail "analyze gave no NEA"
if "$bin" analyze --db store.db --mission no-such-mission > missing.log 2>&1; then
  fail "an unknown mission name was accepted"
fi
grep -q 'installed: cygnss-nst, noaa20-attitude, pujiang1' missing.log ||
  { cat missing.log >&2; fail "an unknown name does not list the installed dictionaries"; }

port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$bin" serve --db store.db --listen "127.0.0.1:$port" > serve.log 2>&1 &
server_pid=$!
for _ in $(seq 100); do
  curl -fsS "http://127.0.0.1:$port/healthz" > healthz.json 2>/dev/null && break
  sleep 0.1
done
grep -q '"ok"' healthz.json 2>/dev/null || { cat serve.log >&2; fail "serve did not answer /healthz"; }
# The console is inside the binary: its page and its bundle, gzip-compressed on request.
curl -fsS "http://127.0.0.1:$port/orbits/1" | grep -q '<title>StarAcc</title>' || fail "no console page"
curl -fsS -H 'Accept-Encoding: gzip' -D console.headers -o /dev/null "http://127.0.0.1:$port/assets/app.js" ||
  fail "no console bundle"
grep -qi '^content-encoding: gzip' console.headers || fail "the console bundle did not go gzip-compressed"
# systemctl reload's signal: the settings are reloaded and the daemon goes on serving.
kill -HUP "$server_pid"
for _ in $(seq 50); do grep -q 'reload: done' serve.log && break; sleep 0.1; done
grep -q 'reload: done' serve.log || { cat serve.log >&2; fail "SIGHUP did not reload"; }
curl -fsS "http://127.0.0.1:$port/healthz" > /dev/null || fail "serve stopped answering after SIGHUP"
kill -TERM "$server_pid"
status=0
wait "$server_pid" || status=$?
server_pid=""
[ "$status" -eq 0 ] || { cat serve.log >&2; fail "serve exited $status on SIGTERM"; }

if command -v systemd-analyze > /dev/null; then
  # The unit as installed, its ExecStart pointed at the unpacked binary, its manual
  # page found in the unpacked tree.
  sed "s|/usr/bin/staracc|$bin|" "$root/lib/systemd/system/staracc.service" > "$work/staracc.service"
  MANPATH=$root/usr/share/man systemd-analyze verify "$work/staracc.service" ||
    fail "systemd-analyze verify"
  exposure=$(systemd-analyze security --offline=true "$work/staracc.service" 2>/dev/null |
    sed -n 's/.*Overall exposure level for staracc.service: \([0-9.]*\).*/\1/p')
  echo "package_test: unit verified; systemd-analyze security exposure $exposure"
else
  echo "package_test: no systemd-analyze here; the unit was not verified"
fi
echo "package_test: ok"
