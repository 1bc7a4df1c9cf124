#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs every Debian 12 package that StarAcc's build, tests and benchmarks need.
# Idempotent and quiet: packages already present are not fetched again, and the
# package index is refreshed at most once per run (only when something is missing).
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev              # linear algebra (attitude, analysis)
  nlohmann-json3-dev         # JSON output, mission dictionary
  libsqlite3-dev sqlite3     # the store
  libpq-dev                  # the store's PostgreSQL backend (libpq)
  postgresql-15              # its tests start a throwaway cluster (tests/support/postgres_cluster.sh)
  libboost-dev               # Asio, Beast, CRC (header-only parts)
  libfec-dev                 # Reed-Solomon (255,223) of CCSDS 131.0-B
  libsystemd-dev             # sd_notify: Type=notify, STATUS and the watchdog under systemd
  libssl-dev openssl         # HTTPS for the API (Asio's SSL); openssl makes the test certificates
  libgtest-dev libgmock-dev  # unit tests
  libbenchmark-dev           # benchmarks
  wrk time curl python3      # the demo, bench/ scripts (HTTP load, memory, JSON), lint keys
  python3-numpy python3-scipy  # bench/reference: METHODS.md again in numpy/scipy, a test and a benchmark
  lintian help2man           # the Debian package: its check, and staracc(1) from the help texts
  prometheus                 # promtool checks /metrics in the tests (Debian also starts its server)
  clang libclang-rt-14-dev   # the asan preset (sanitizers, libFuzzer)
  clang-format clang-tidy    # deploy/lint.sh: formatting and the stated clang-tidy checks
  gzip                       # the console's assets go compiled in with their gzip form
  chromium                   # the console's browser test, headless (web/test/)
)
# The console is bundled with npm packages (web/package-lock.json): Node.js and npm
# from Debian unless the machine has them already (a NodeSource Node.js brings its
# own npm, which Debian's npm package would conflict with).
command -v npm > /dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
