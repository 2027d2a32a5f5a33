#!/usr/bin/env bash
# The main job on the built-in demo: simulate a drill session and run what the pipeline has.
set -euo pipefail
build="$1"
out="$2"
cli="$build/app/actuate-cli"
mkdir -p "$out"
rm -rf "$out/session"
echo "== simulating a 120-trial drill session (seed 1) into $out/session"
"$cli" simulate --object drill --trials 120 --seed 1 --out "$out/session"
echo "== inspecting it"
"$cli" inspect "$out/session"
echo "== detecting touch and actuation events (paper defaults)"
"$cli" detect "$out/session" --out "$out/detect"
echo "== results in $out/detect: events.csv, T.ply, A_plus.ply, A_minus.ply"
