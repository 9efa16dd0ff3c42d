#!/usr/bin/env bash
# The stages that read results link no engine: with every engine off, the
# `modalbench` binary writes the same report, comparison and cost table,
# byte for byte, as a build with every engine, from the same results; and
# the dependency graph of the full configuration has no path from the
# libraries behind report, compare, cost (and the records and sweep results
# they read) to an engine library. The time written, the output folder and
# the build's commit are set aside before the comparison.
#
#   engine_free_test.sh SOURCE_DIR FULL_BIN_DIR WORK_DIR [PYTHON3]
set -euo pipefail
src=$1 full=$2 work=$3 python=${4:-python3}
rm -rf "$work"
mkdir -p "$work"
log=$work/log.txt
fail() { echo "engine_free_test: $*" >&2; tail -n 30 "$log" >&2 || true; exit 1; }

# 1. The dependency graph of the full configuration.
cmake -S "$src" -B "$work/graph" -G Ninja --graphviz="$work/graph/deps.dot" >>"$log" 2>&1 ||
  fail "configuring the full graph failed"
"$python" "$src/tests/records/layering.py" "$work/graph/deps.dot" modalbench_report \
  modalbench_compare modalbench_cost modalbench_records modalbench_sweep modalbench_bench_common ||
  fail "a library that reads results reaches an engine (above)"

# 2. modalbench with every engine off (each MODALBENCH_WITH_ option of engines/).
off=()
while read -r option; do off+=("-D$option=OFF"); done < <(
  grep -o 'option(MODALBENCH_WITH_[A-Z0-9_]*' "$src/engines/CMakeLists.txt" | cut -d'(' -f2)
[ ${#off[@]} -gt 0 ] || fail "no MODALBENCH_WITH_ option found in engines/CMakeLists.txt"
cmake -S "$src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMODALBENCH_WERROR=ON \
  -DMODALBENCH_BUILD_TESTS=OFF -DMODALBENCH_BUILD_BENCHMARKS=OFF "${off[@]}" >>"$log" 2>&1 ||
  fail "configuring with every engine off failed"
cmake --build "$work/build" --target modalbench >>"$log" 2>&1 || fail "building with every engine off failed"
bare=$work/build/bin/modalbench
"$bare" list | grep -q 'none: every engine was turned off' ||
  fail "the engine-free build lists engines: $("$bare" list | head -3)"

# 3. Two small sweeps made by the full build, then the same commands with each binary.
"$full/modalbench" sweep --engines '*' --scenarios paper,damped --dt 1e-2,3e-3 --duration 0.5 \
  --out "$work/before" >>"$log" 2>&1 || fail "the full build's sweep failed"
"$full/modalbench" sweep --engines '*' --scenarios paper,damped --dt 1e-2,3e-3 --duration 0.6 \
  --out "$work/after" >>"$log" 2>&1 || fail "the full build's second sweep failed"
bench=$src/tests/report/data/report_bench.json
for kind in full bare; do
  bin=$full/modalbench
  [ "$kind" = bare ] && bin=$bare
  o=$work/out-$kind
  mkdir -p "$o"
  "$bin" report "$work/before" --bench "$bench" --out "$o/report" >"$o/report.txt" 2>&1 ||
    fail "$kind: report failed: $(cat "$o/report.txt")"
  set +e
  "$bin" compare "$work/before" "$work/after" --out "$o/compare" >"$o/compare.txt" 2>&1
  echo "exit $?" >>"$o/compare.txt"
  set -e
  "$bin" cost "$work/before" --bench "$bench" >"$o/cost.txt" 2>&1 ||
    fail "$kind: cost failed: $(cat "$o/cost.txt")"
  # What may differ: the time each was written at, the folder it was
  # written to, and the commit each binary was built at (a tree edited
  # between the two builds is "-dirty" in one of them).
  grep -rlE 'UTC|out-|commit' "$o" | while read -r f; do
    sed -i -E -e 's/[0-9]{4}-[0-9]{2}-[0-9]{2} [0-9]{2}:[0-9]{2}:[0-9]{2} UTC/(time)/g' \
      -e "s#$o#(out)#g" -e 's/commit [0-9a-f]{40}(-dirty)?/commit (commit)/g' "$f"
  done
done
# The output folders' markers hold the hashes of their files before the
# lines above rewrote them; the files themselves are compared.
diff -r -x .modalbench-output "$work/out-full" "$work/out-bare" >"$work/diff.txt" 2>&1 ||
  fail "the engine-free build's outputs differ: $(head -c 2000 "$work/diff.txt")"
echo "engine_free_test: report, compare and cost are the same bytes with every engine off"
