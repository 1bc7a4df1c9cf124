#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The habits CI holds the code to: every C++ file formatted by the repository's
# .clang-format, every source file with its SPDX licence line, and no finding of the checks .clang-tidy states (tests/.clang-tidy
# leaves one out for the tests), over the libraries, the service, the tests and the
# benchmarks.
#
#   deploy/lint.sh           both; needs a dev build (cmake --build --preset dev): units
#                            unchanged since they passed, here or where
#                            deploy/lint-passed.txt was written, are not checked again
#                            (LINT_CACHE=0: every one, as CI checks)
#   deploy/lint.sh format    formatting only
#   deploy/lint.sh fix       reformat in place
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}

# The files git tracks and those it would (new, not yet added, not ignored): a new
# file is checked before its first commit.
mapfile -t sources < <(git ls-files --cached --others --exclude-standard -- 'lib/*.cpp' 'lib/*.hpp' 'service/*.cpp' 'service/*.hpp' \
                                      'tests/*.cpp' 'tests/*.hpp' 'bench/*.cpp')

if [ "$what" = fix ]; then
  clang-format -i "${sources[@]}"
  exit 0
fi

if [ "$what" = all ] || [ "$what" = format ]; then
  echo "lint: clang-format over ${#sources[@]} files"
  clang-format --dry-run --Werror "${sources[@]}"
  # Every source file says its licence in its first lines (the data, JSON and the
  # Debian control files, which have no comments, aside).
  mapfile -t licensed < <(git ls-files --cached --others --exclude-standard -- '*.cpp' '*.hpp' '*.js' '*.cjs' '*.css' '*.html' '*.sql' \
                            '*.sh' '*.py' '*.cmake' '*CMakeLists.txt' '*.conf' '*.service' \
                            .ci/run .clang-format '*.clang-tidy' .gitignore \
                            'deploy/debian/post*' 'deploy/debian/prerm' |
                          grep -v '^tests/fuzz/\(seeds\|regressions\)/')
  unlicensed=()
  for f in "${licensed[@]}"; do
    head -3 "$f" | grep -q 'SPDX-License-Identifier: Apache-2.0' || unlicensed+=("$f")
  done
  if [ ${#unlicensed[@]} -gt 0 ]; then
    echo "lint: no 'SPDX-License-Identifier: Apache-2.0' in the first three lines of:" >&2
    printf '  %s\n' "${unlicensed[@]}" >&2
    exit 1
  fi
  echo "lint: an SPDX licence line in each of ${#licensed[@]} source files"
fi

if [ "$what" = all ]; then
  [ -f build-dev/compile_commands.json ] || { echo "lint: run 'cmake --preset dev' first" >&2; exit 2; }
  mapfile -t units < <(git ls-files --cached --others --exclude-standard -- 'lib/*.cpp' 'service/*.cpp' 'tests/*.cpp' 'bench/*.cpp')
  # A unit whose key (deploy/lint_keys.py: the clang-tidy version, the checks, its
  # flags, its bytes and those of every header it includes) passed before is not
  # checked again: the verdict is a function of those. Keys that passed are kept in
  # build-dev/lint-cache/ and, for the units of the tree as committed, in
  # deploy/lint-passed.txt, which this run rewrites: a fresh clone (a new machine's)
  # checks only the units whose inputs differ from those that passed where the file
  # was written. LINT_CACHE=0 checks every unit, as CI does (.ci/run).
  cache=build-dev/lint-cache
  passed=deploy/lint-passed.txt
  mkdir -p "$cache"
  declare -A key_of=()
  if [ "${LINT_CACHE:-1}" != 0 ]; then
    while read -r key unit; do key_of[$unit]=$key; done < <(python3 deploy/lint_keys.py build-dev "${units[@]}")
    if [ -f "$passed" ]; then
      while read -r key; do [ -n "$key" ] && touch "$cache/$key"; done < <(grep -v '^#' "$passed")
    fi
  fi
  todo=()
  for u in "${units[@]}"; do
    [ -n "${key_of[$u]:-}" ] && [ -f "$cache/${key_of[$u]}" ] || todo+=("$u")
  done
  echo "lint: clang-tidy over ${#todo[@]} of ${#units[@]} translation units" \
       "($((${#units[@]} - ${#todo[@]})) unchanged since they passed)"
  # Two at a time (the machine has two cores); any finding is an error (.clang-tidy).
  # A unit that passes has its key recorded.
  for u in "${todo[@]}"; do printf '%s %s\n' "$u" "${key_of[$u]:-none}"; done |
    xargs -r -P2 -L1 sh -c 'clang-tidy -p build-dev --quiet "$0" 2>/dev/null &&
                         { [ "$1" = none ] || touch "'"$cache"'/$1"; }'
  # Every unit passed (a finding stops the run above): record the keys of this tree.
  if [ "${LINT_CACHE:-1}" != 0 ]; then
    {
      echo "# SPDX-License-Identifier: Apache-2.0"
      echo "# clang-tidy keys of the units that passed (deploy/lint.sh writes this; commit it)."
      for u in "${units[@]}"; do
        if [ -n "${key_of[$u]:-}" ] && [ -f "$cache/${key_of[$u]}" ]; then echo "${key_of[$u]}"; fi
      done | sort -u
    } > "$passed.new"
    mv "$passed.new" "$passed"
  fi
fi
echo "lint: clean"
