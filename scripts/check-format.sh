#!/usr/bin/env bash
# Checks every tracked C++ source and header against .clang-format (clang-format --dry-run
# --Werror); prints the files that differ and exits 1 if any does. `--fix` rewrites them.
# Used by CI (.ci/run). The formatter is Debian's clang-format 14 (scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

formatter=""
for candidate in clang-format-14 clang-format; do
  if command -v "$candidate" >/dev/null; then
    formatter=$candidate
    break
  fi
done
if [[ -z $formatter ]]; then
  echo "check-format: clang-format is not installed (scripts/install-deps.sh installs it)" >&2
  exit 1
fi

mapfile -t files < <(git ls-files '*.cpp' '*.h' | grep -v '/node_modules/')
if [[ ${1:-} == --fix ]]; then
  "$formatter" -i "${files[@]}"
  exit 0
fi

failed=()
for file in "${files[@]}"; do
  if ! "$formatter" --dry-run --Werror "$file" >/dev/null 2>&1; then
    failed+=("$file")
  fi
done
if ((${#failed[@]} > 0)); then
  echo "check-format: ${#failed[@]} of ${#files[@]} files differ from .clang-format:" >&2
  printf '  %s\n' "${failed[@]}" >&2
  echo "run: bash scripts/check-format.sh --fix" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files match .clang-format" >&2
