#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (the asan preset, into
# build-asan/). `.ci/run` runs it after the README's test command.
#
#   bash packaging/sanitize.sh          the fast tests (all but snapshots, packaging and "slow")
#   bash packaging/sanitize.sh --all    every test
#
# Any sanitizer report fails the test that made it (halt_on_error, abort_on_error). Leak
# detection is off: Qt, VTK and Mesa keep allocations until exit (docs/testing.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="${ACTUATE_JOBS:-$(nproc)}"
exclude="snapshot|packaging|slow"
[ "${1:-}" = "--all" ] && exclude="packaging"
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1

bash "$root/packaging/install-deps.sh"
cd "$root"
# Configured every time: the preset's flags then apply to an existing build-asan/ as well.
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"

export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd build-asan
xvfb-run -a -s "-screen 0 1280x1024x24" \
  ctest --output-on-failure -j "$jobs" --timeout 1200 -LE "$exclude"
