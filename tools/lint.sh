#!/usr/bin/env bash
# Checks the tree the way CI does: clang-format (no changes needed) and clang-tidy (.clang-tidy,
# warnings are errors) on every C++ source of the project.
#
#   tools/lint.sh            both checks
#   tools/lint.sh format     clang-format only (fast)
#   tools/lint.sh tidy       clang-tidy only; needs build/release/compile_commands.json
#   tools/lint.sh fix        reformat in place
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
mode=${1:-all}
mapfile -t sources < <(git ls-files -co --exclude-standard -- 'cad/*' 'scenes/*' 'sim/*' 'recog/*' 'tools/*' 'tests/*' |
  grep -E '\.(h|cpp)$' | while read -r f; do [[ -f "$f" ]] && echo "$f"; done)

check_format() {
  local bad=()
  for f in "${sources[@]}"; do
    clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
  done
  if ((${#bad[@]})); then
    echo "not clang-formatted (run tools/lint.sh fix):" >&2
    printf '  %s\n' "${bad[@]}" >&2
    return 1
  fi
  echo "clang-format: ${#sources[@]} files clean"
}

check_tidy() {
  local db=${PALLETLAB_BUILD_DIR:-build/release}
  [[ -f "$db/compile_commands.json" ]] || { echo "tools/lint.sh: no $db/compile_commands.json; build first" >&2; return 1; }
  local cpps=()
  for f in "${sources[@]}"; do [[ "$f" == *.cpp ]] && cpps+=("$f"); done
  printf '%s\n' "${cpps[@]}" | xargs -P "$(nproc)" -n 4 clang-tidy -p "$db" --quiet 2>/dev/null
  echo "clang-tidy: ${#cpps[@]} files clean"
}

case "$mode" in
  format) check_format ;;
  tidy) check_tidy ;;
  all) check_format && check_tidy ;;
  fix) clang-format -i "${sources[@]}" ;;
  *) echo "usage: tools/lint.sh [format|tidy|all|fix]" >&2; exit 2 ;;
esac
