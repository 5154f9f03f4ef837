#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for a fixed number of runs, from its seed corpus
# (tests/fuzz/corpus/<target>/, read only), and fails on any finding.
#
#   tests/fuzz/run_fuzzers.sh BUILD_DIR [TARGET ...]
#
# BUILD_DIR: a build configured with -DJOINTSYNTH_FUZZ=ON (clang) where `fuzz_all` was built.
# TARGET: a subset, by name without the fuzz_ prefix (default: all). Environment:
#   FUZZ_RUNS_SCALE  multiplies every target's run count (default 1; 0.1 for a quick look)
#   FUZZ_JOBS        targets run at once (default 2)
#   FUZZ_SEED        libFuzzer's -seed (default 1: CI explores the same inputs every time)
#   FUZZ_MAX_SECONDS a safety net: no target runs longer (default 60 s; it then stops early, not failing)
#   FUZZ_OUT         where logs, new corpus entries and findings go (default BUILD_DIR/fuzz-runs)
# A finding (crash, sanitizer report, leak, timeout, out-of-memory, failed property check) leaves
# its input in FUZZ_OUT/<target>/ and prints the command that reproduces it; turn it into a unit
# test of the reader (tests/<top>/<room>/) with the fix.
set -uo pipefail
if [ $# -lt 1 ] || [ ! -d "$1" ]; then
  echo "usage: $0 BUILD_DIR [TARGET ...]" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
shift
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)

# Runs per target, sized so that all of them take about 3 minutes on 2 cores: each about 25 CPU
# seconds at the rate measured at 1/8 of these counts (tests/fuzz/README.md; a target slows as its
# corpus grows). The order runs the slowest first.
declare -A runs=(
  [scene]=80000
  [studio_request]=150000
  [seg_script]=300000
  [state]=225000
  [kinematics]=140000
  [run_folder]=60000
  [mesh_stl]=540000
  [mesh_obj]=500000
  [mesh_ply]=400000
  [mesh_vtk]=520000
  [mesh_vtp]=320000
)
order=(scene studio_request seg_script state kinematics run_folder mesh_stl mesh_obj mesh_ply mesh_vtk mesh_vtp)
if [ $# -gt 0 ]; then order=("$@"); fi

scale=${FUZZ_RUNS_SCALE:-1}
jobs=${FUZZ_JOBS:-2}
seed=${FUZZ_SEED:-1}
out=${FUZZ_OUT:-$build/fuzz-runs}
# A safety net, not the measure: no target may take more than this many seconds.
cap=${FUZZ_MAX_SECONDS:-60}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$source_dir/tests/lsan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

for t in "${order[@]}"; do
  if [ -z "${runs[$t]:-}" ]; then echo "run_fuzzers: unknown target '$t' (known: ${!runs[*]})" >&2; exit 2; fi
  if [ ! -x "$build/tests/fuzz/fuzz_$t" ]; then
    echo "run_fuzzers: $build/tests/fuzz/fuzz_$t is not built (cmake --build $build --target fuzz_all)" >&2
    exit 2
  fi
  if [ ! -d "$here/corpus/$t" ]; then echo "run_fuzzers: no seed corpus $here/corpus/$t" >&2; exit 2; fi
done

run_one() {
  local t=$1
  local n
  n=$(awk -v r="${runs[$t]}" -v s="$scale" 'BEGIN { n = int(r * s); print (n < 1 ? 1 : n) }')
  rm -rf "${out:?}/$t"
  mkdir -p "$out/$t/corpus"
  local start=$SECONDS
  # The first corpus folder receives new inputs; the seed folder is only read.
  # CPU seconds (user + system) as well as wall time: on a shared machine only the first is a measure.
  local TIMEFORMAT='%U %S'
  { time "$build/tests/fuzz/fuzz_$t" -runs="$n" -seed="$seed" -max_len=8192 -timeout=20 -rss_limit_mb=2048 \
    -max_total_time="$cap" -print_final_stats=1 -artifact_prefix="$out/$t/" \
    "$out/$t/corpus" "$here/corpus/$t" >"$out/$t/log" 2>&1; } 2>"$out/$t/cpu"
  local rc=$?
  local cpu
  cpu=$(awk 'NF == 2 { printf "%.1f", $1 + $2 }' "$out/$t/cpu")
  local done_line cov
  done_line=$(grep -a -m1 '^Done ' "$out/$t/log" || true)
  cov=$(grep -a -E '^#[0-9]+.*(DONE|INITED)' "$out/$t/log" | tail -1 | grep -o -E 'cov: [0-9]+ ft: [0-9]+' || true)
  echo "$rc" >"$out/$t/rc"
  printf 'fuzz_%-15s exit %3d  %4d s wall  %6s s CPU  %s  %s\n' "$t" "$rc" $((SECONDS - start)) "${cpu:-?}" \
    "${done_line:-no 'Done' line}" "$cov" \
    >"$out/$t/summary"
}

mkdir -p "$out"
echo "run_fuzzers: ${#order[@]} targets, FUZZ_RUNS_SCALE=$scale, seed $seed, $jobs at a time, output in $out"
total_start=$SECONDS
running=0
for t in "${order[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
  run_one "$t" &
  running=$((running + 1))
done
wait

failed=0
for t in "${order[@]}"; do
  cat "$out/$t/summary"
  rc=$(cat "$out/$t/rc")
  if [ "$rc" -ne 0 ] || ! grep -a -q '^Done ' "$out/$t/log"; then
    failed=$((failed + 1))
    echo "---- fuzz_$t FAILED (exit $rc); the end of $out/$t/log:"
    tail -n 40 "$out/$t/log"
    for a in "$out/$t"/crash-* "$out/$t"/leak-* "$out/$t"/timeout-* "$out/$t"/oom-* "$out/$t"/slow-unit-*; do
      [ -e "$a" ] || continue
      echo "  finding: $a ($(stat -c %s "$a") bytes); reproduce: $build/tests/fuzz/fuzz_$t $a"
      echo "  base64: $(head -c 2048 "$a" | base64 -w0)"
    done
    echo "----"
  fi
done
cpu_total=$(for t in "${order[@]}"; do cat "$out/$t/cpu"; done | awk 'NF == 2 { s += $1 + $2 } END { printf "%.0f", s }')
echo "run_fuzzers: $((${#order[@]} - failed)) of ${#order[@]} targets clean in $((SECONDS - total_start)) s wall, ${cpu_total} s CPU"
[ "$failed" -eq 0 ]
