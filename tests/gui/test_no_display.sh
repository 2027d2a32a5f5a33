#!/usr/bin/env bash
# test_no_display.sh ACTUATE WORK_DIR VERSION: the workbench without a display. --version works,
# a plain start says why it cannot open, and --demo falls back to the headless pipeline, which
# writes the results and a snapshot.
set -euo pipefail
actuate="$1"; work="$2"; version="$3"
fail() { echo "no-display test: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"; cd "$work"
export XDG_CACHE_HOME="$work/cache" XDG_CONFIG_HOME="$work/config"
unset DISPLAY WAYLAND_DISPLAY QT_QPA_PLATFORM

out=$("$actuate" --version 2>/dev/null) || fail "--version failed without a display"
[ "$out" = "actuate $version" ] || fail "--version printed '$out'"

set +e
msg=$("$actuate" 2>&1); code=$?
set -e
[ "$code" -eq 1 ] || fail "a plain start without a display exited $code, not 1"
case "$msg" in *"no display"*) ;; *) fail "no message about the display: $msg" ;; esac

"$actuate" --demo > demo.log 2>&1 || { cat demo.log; fail "--demo without a display failed"; }
[ -s actuate-demo/result/density.ply ] || fail "the headless demo wrote no density.ply"
if command -v xvfb-run > /dev/null; then
  [ -s actuate-demo/snapshot.png ] || fail "the headless demo wrote no snapshot"
fi
echo "no-display test: ok"
