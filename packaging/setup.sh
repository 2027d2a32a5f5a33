#!/usr/bin/env bash
# The README's two commands:
#   bash packaging/setup.sh demo   install what is missing, build, run the main job on the demo
#   bash packaging/setup.sh test   install what is missing, build, run the whole test suite
# Build tree: $ACTUATE_BUILD_DIR (default build/). Demo output: $ACTUATE_DEMO_DIR (default out/demo).
set -euo pipefail
mode="${1:-}"
case "$mode" in demo|test) ;; *) echo "usage: $0 demo|test" >&2; exit 2 ;; esac

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ACTUATE_BUILD_DIR:-$root/build}"
jobs="${ACTUATE_JOBS:-$(nproc)}"
# ccache keyed on paths relative to the checkout, so a fresh clone reuses earlier builds.
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1

bash "$root/packaging/install-deps.sh"

# Configure once; later runs only build what changed.
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j "$jobs"

if [ "$mode" = demo ]; then
  exec bash "$root/packaging/demo.sh" "$build" "${ACTUATE_DEMO_DIR:-$root/out/demo}"
fi

# Rendering tests need an X server; Debian's VTK renders through X, so run under Xvfb.
cd "$build"
xvfb-run -a -s "-screen 0 1280x1024x24" ctest --output-on-failure -j "$jobs" --timeout 600
