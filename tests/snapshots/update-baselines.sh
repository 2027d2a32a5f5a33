#!/usr/bin/env bash
# Copies snapshot outputs from the build tree over the committed baselines (docs/testing.md).
#
#   tests/snapshots/update-baselines.sh [--build-dir DIR | --manifest FILE] [--all] [NAME...]
#
#   (no NAME)  every snapshot whose last run failed for a missing baseline or a mismatch
#   NAME...    these snapshots (as in snapshot.NAME), whether their last run failed or not
#   --all      every snapshot that has an output
#   --build-dir DIR   the build tree (default: $ACTUATE_BUILD_DIR, else build/ in the checkout)
#
# The list of snapshots comes from DIR/tests/snapshots/snapshots.manifest, written by CMake;
# tests declared WILL_FAIL own no baseline and are not in it. Run the snapshot tests first
# (ctest -L snapshot), and look at every baseline this changes before committing it.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${ACTUATE_BUILD_DIR:-$root/build}"
manifest=""
all=0
names=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build="${2:?--build-dir needs a folder}"; shift 2 ;;
    --manifest) manifest="${2:?--manifest needs a file}"; shift 2 ;;
    --all) all=1; shift ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "update-baselines.sh: unknown option $1" >&2; exit 2 ;;
    *) names+=("${1#snapshot.}"); shift ;;
  esac
done
manifest="${manifest:-$build/tests/snapshots/snapshots.manifest}"
if [ ! -f "$manifest" ]; then
  echo "update-baselines.sh: no snapshot list at $manifest (configure the build first, or give" \
    "--build-dir)" >&2
  exit 1
fi

declare -A output_of baseline_of
order=()
while IFS=$'\t' read -r name output baseline; do
  case "$name" in ''|'#'*) continue ;; esac
  output_of[$name]="$output"
  baseline_of[$name]="$baseline"
  order+=("$name")
done <"$manifest"

status=0
selected=()
if [ ${#names[@]} -gt 0 ]; then
  for name in "${names[@]}"; do
    if [ -z "${output_of[$name]+set}" ]; then
      echo "update-baselines.sh: no snapshot test named $name owns a baseline (WILL_FAIL tests" \
        "own none)" >&2
      status=1
    else
      selected+=("$name")
    fi
  done
else
  for name in "${order[@]}"; do
    failed="$(dirname "${output_of[$name]}")/$name.failed"
    if [ "$all" = 1 ] && [ -f "${output_of[$name]}" ]; then
      selected+=("$name")
    elif [ -f "$failed" ]; then
      selected+=("$name")
    fi
  done
fi

declare -A written
updated=()
for name in "${selected[@]}"; do
  output="${output_of[$name]}"
  baseline="${baseline_of[$name]}"
  if [ ! -f "$output" ]; then
    echo "update-baselines.sh: $name: no output at $output; run ctest -R '^snapshot\\.$name\$'" \
      "first" >&2
    status=1
    continue
  fi
  if [ -n "${written[$baseline]+set}" ]; then
    # Tests sharing a baseline (drill-camera-file and drill-iso): the first one writes it.
    echo "update-baselines.sh: $name: skipped; $baseline was just written from" \
      "${written[$baseline]}" >&2
    continue
  fi
  mkdir -p "$(dirname "$baseline")"
  cp "$output" "$baseline"
  rm -f "$(dirname "$output")/$name.failed"
  written[$baseline]="$name"
  updated+=("$baseline")
  echo "updated $baseline  (from $output)"
done

if [ ${#updated[@]} -eq 0 ]; then
  echo "No baseline changed."
else
  echo
  echo "${#updated[@]} baseline(s) changed. Look at every one before committing it:"
  printf '  %s\n' "${updated[@]}"
fi
exit $status
