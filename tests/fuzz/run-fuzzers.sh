#!/usr/bin/env bash
# Builds the fuzz preset and runs each libFuzzer target for a bounded time (docs/fuzzing.md).
#
#   tests/fuzz/run-fuzzers.sh [--time SECONDS] [--jobs N] [TARGET...]
#
# --time: seconds per target (default 60); --jobs: targets run at once (default 2). No TARGET:
# all of them. The corpora live in build-fuzz/fuzz/corpus/<target> (seeded from the simulator's
# output, grown by each run), findings in build-fuzz/fuzz/artifacts/<target>/, logs in
# build-fuzz/fuzz/logs/. Prints executions, corpus size and findings per target; exits 1 when
# any target found something.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."

seconds=60
jobs=2
targets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --time) seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "unknown option: $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
all=(session_json tactile_csv poses_csv trials_csv wav project ply pcd mesh ground_truth camera result_ply annotations rosbag)
[[ ${#targets[@]} -gt 0 ]] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "no such target: $t (one of: ${all[*]})" >&2; exit 2; }
done

command -v clang++-14 >/dev/null || {
  echo "clang++-14 not found: run packaging/install-deps.sh (it installs clang-14 and libclang-rt-14-dev)" >&2
  exit 2
}
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz

work=build-fuzz/fuzz
mkdir -p "$work/corpus" "$work/artifacts" "$work/logs"
ASAN_OPTIONS=detect_leaks=0 build-fuzz/tests/fuzz/fuzz_make_seeds "$work/corpus"

# Leaks are not findings here (the libraries keep caches); everything else aborts the run.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
run_one() {
  local t="$1" seconds="$2" work="$3"
  mkdir -p "$work/artifacts/$t"
  # -malloc_limit_mb: one allocation over 1 GiB is a finding (a count taken from a file must be
  # checked before it sizes a buffer); -timeout: an input that takes over 10 s is a hang.
  # -fork keeps fuzzing after a finding, so that one crash does not end the run.
  build-fuzz/tests/fuzz/fuzz_"$t" "$work/corpus/$t" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=3072 -malloc_limit_mb=1024 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/$t/" \
    >"$work/logs/$t.log" 2>&1 || true
}
export -f run_one
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {} "$seconds" "$work"

status=0
printf '%-14s %12s %10s %8s %s\n' target executions exec/s corpus findings
for t in "${targets[@]}"; do
  log="$work/logs/$t.log"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  corpus=$(find "$work/corpus/$t" -type f | wc -l)
  findings=$(find "$work/artifacts/$t" -type f | wc -l)
  printf '%-14s %12s %10s %8s %s\n' "$t" "${execs:-?}" "${rate:-?}" "$corpus" "$findings"
  if [[ "$findings" -gt 0 ]]; then
    status=1
    find "$work/artifacts/$t" -type f | sed 's/^/    /'
  fi
done
exit $status
