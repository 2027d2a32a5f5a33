#!/usr/bin/env bash
# The main job on the built-in demo: simulate a drill session, process it, evaluate the result.
set -euo pipefail
build="$1"
out="$2"
cli="$build/app/actuate-cli"
# With a display the main job is the workbench on the demo; without one (or with
# ACTUATE_HEADLESS=1) the same pipeline runs headless and writes its results and a snapshot.
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && [ -z "${ACTUATE_HEADLESS:-}" ] && [ -x "$build/app/actuate" ]; then
  echo "== opening the workbench on the demo (ACTUATE_HEADLESS=1 for the headless run)"
  exec "$build/app/actuate" --demo
fi
mkdir -p "$out"
rm -rf "$out/session"
echo "== simulating a 120-trial drill session (seed 1) into $out/session"
"$cli" simulate --object drill --trials 120 --seed 1 --out "$out/session"
echo "== inspecting it"
"$cli" inspect "$out/session"
echo "== the whole pipeline: detection, registration onto the model, density"
rm -rf "$out/result"
# The snapshot renders through X (Debian's VTK): without a display, under Xvfb.
if [ -n "${DISPLAY:-}" ]; then
  "$cli" process "$out/session" --out "$out/result" --snapshot "$out/snapshot.png"
else
  xvfb-run -a -s "-screen 0 1280x1024x24" \
    "$cli" process "$out/session" --out "$out/result" --snapshot "$out/snapshot.png"
fi
echo "== compared with the simulator's ground truth"
"$cli" evaluate "$out/result"
echo "== results in $out/result (density.ply/.pcd, T/A_plus/A_minus.ply, events.csv, transform.json, report.json)"
echo "== snapshot of the density on the model: $out/snapshot.png"
