#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# METHODS.md implemented twice must give the same figures: StarAcc's engine, and the
# numpy/scipy reference written from the page alone (bench/reference). Two simulated
# orbits with lost frames, the CCD's invalid minutes, errors slower than the window and
# a platform whose rate swings, so that every method has gaps and segments to handle.
#
#   reference_agrees.sh STARACC_BINARY SOURCE_DIR
set -euo pipefail
staracc=$1
source_dir=$2
python=/usr/bin/python3
if ! "$python" -c 'import numpy, scipy' 2>/dev/null; then
  echo "reference_agrees: Debian's python3-numpy and python3-scipy are needed (deploy/install-deps.sh)" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$staracc" simulate --orbits 2 --seed 7 --faults --slow-error CCD=4@300 --rate-swing 0.6 \
  --out "$work/pass.cadu" > /dev/null
"$staracc" ingest --db "$work/pass.db" "$work/pass.cadu" > /dev/null
"$staracc" analyze --db "$work/pass.db" --json > "$work/staracc.json"
"$python" "$source_dir/bench/reference/methods_reference.py" "$work/pass.db" > "$work/reference.json"
"$python" "$source_dir/bench/reference/compare.py" --tolerance 1e-6 "$work/reference.json" "$work/staracc.json"
