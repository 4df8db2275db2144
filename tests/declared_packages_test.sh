#!/usr/bin/env bash
# The declared-packages check can fail: with libxrandr-dev taken out of a copy of setup.sh's
# list (GLFW's native header includes X11/extensions/Xrandr.h, and libglfw3-dev only
# recommends that package), it must exit 1 and name the header and the package.
# Usage: declared_packages_test.sh SOURCE_DIR BUILD_DIR WORK_DIR
set -u
src=$1 build=$2 work=$3
mkdir -p "$work"
grep -q 'libxrandr-dev' "$src/scripts/setup.sh" || { echo "setup.sh does not list libxrandr-dev"; exit 1; }
sed 's/ libxrandr-dev / /' "$src/scripts/setup.sh" > "$work/setup.sh"
grep -q 'libxrandr-dev' "$work/setup.sh" && { echo "could not take libxrandr-dev out of the copy"; exit 1; }
out=$("$src/scripts/declared_packages.py" "$build" --setup "$work/setup.sh" 2>&1)
status=$?
echo "$out"
[ "$status" -eq 1 ] || { echo "expected exit 1, got $status"; exit 1; }
echo "$out" | grep -q 'X11/extensions/Xrandr.h: from libxrandr-dev' \
  || { echo "the check did not name Xrandr.h and libxrandr-dev"; exit 1; }
echo "$out" | grep -qE '^declared-packages: undeclared: (.* )?libxrandr-dev[ ;]' \
  || { echo "the check's summary does not name libxrandr-dev"; exit 1; }
echo "ok: the check names libxrandr-dev"
