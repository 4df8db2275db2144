#!/usr/bin/env bash
# Checks every C and C++ source git tracks against .clang-format with Debian's clang-format
# (installing it when missing): exit 1 naming each file and line that differ. With --fix it
# rewrites them in place instead.
# Usage: scripts/format.sh [--fix]
set -euo pipefail
cd "$(dirname "$0")/.."
PKGS=(clang-format)
source scripts/lib/packages.sh
install_missing "${PKGS[@]}"
mapfile -t files < <(git ls-files '*.c' '*.h' '*.cpp' '*.hpp')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  echo "format: ${#files[@]} files formatted"
elif [ $# -eq 0 ]; then
  clang-format --dry-run --Werror "${files[@]}"
  echo "format: ${#files[@]} files as .clang-format has them"
else
  echo "usage: scripts/format.sh [--fix]" >&2
  exit 2
fi
