#!/usr/bin/env bash
# The main job, after the build: the main sweep (every engine variant on
# every scenario of scenarios/main-sweep.toml, at its own duration and four
# time steps: the default sweep without dt = 1e-4),
# the timing benchmark of the steps the report plots, the frequency
# responses, the stability boundary of every variant on every scenario of
# the sweep, and the report of them all. Prints where the report is and how long each part took.
#
#   scripts/report.sh [OUT_DIR]     (default: results/<UTC date and time>)
#
# OUT_DIR gets sweep/ (the results folder, with stability/ in it), bench.json (modalbench-bench's
# JSON), frf/ (the frequency responses, one folder per variant) and report/
# (index.html, README.md, figures/, plots/, data/).
# MODALBENCH_BIN (default build/bin) is where the binaries are;
# MODALBENCH_JOBS (default: every core) how many sweep jobs run at a time.
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${MODALBENCH_BIN:-build/bin}
out=${1:-results/$(date -u +%Y%m%d-%H%M%S)}
jobs=${MODALBENCH_JOBS:-$(nproc)}

for b in modalbench modalbench-bench; do
  if [ ! -x "$bin/$b" ]; then
    echo "report.sh: $bin/$b not found: build first (cmake --preset release && cmake --build --preset release)" >&2
    exit 2
  fi
done
if [ -e "$out" ]; then
  echo "report.sh: $out exists already: give a new folder" >&2
  exit 2
fi
mkdir -p "$out"

now_ms() { echo $(($(date +%s%N) / 1000000)); }
seconds_since() { local d=$(($(now_ms) - $1)); printf '%d.%d' $((d / 1000)) $((d % 1000 / 100)); }
start=$(now_ms)

# 1. The accuracy sweep: each job a `modalbench run` of its own.
t=$(now_ms)
"$bin/modalbench" sweep --config scenarios/main-sweep.toml --out "$out/sweep" --jobs "$jobs"
sweep_s=$(seconds_since "$t")

# 2. Time per step, alone on the machine: the step of every variant on
#    `paper` at its default dt and at each dt of the sweep (the
#    work-precision figure), what the harness adds to it (step_readback,
#    engine_step), and the cost floor: seven repetitions of at least 0.01 s
#    each (a hundred steps even at Simbody's 100 us per step), randomly
#    interleaved (modalbench-bench's default), so that each median has a
#    spread (docs/timing.md) and the columns compared are measured side by
#    side. Short repetitions cost what one long run did (docs/performance.md
#    has the benchmark's time in the main job).
t=$(now_ms)
"$bin/modalbench-bench" \
  --benchmark_filter='^(step|step_readback|engine_step|floor)/[^/]+/paper' \
  --benchmark_min_time=0.01 --benchmark_repetitions=7 \
  --benchmark_enable_random_interleaving=true \
  --benchmark_out="$out/bench.json" --benchmark_out_format=json >"$out/bench.txt"
bench_s=$(seconds_since "$t")

# 3. The frequency response of one variant of every engine (its first
#    first-order one, the cheapest) on `forced` at dt 1e-3, the forcing lowered to F0 = 0.05 N so that
#    the nonlinearity moves the resonance peaks less than the engines do.
t=$(now_ms)
frf_dirs=()
mkdir -p "$out/frf"
# One variant of every engine: the first first-order one `modalbench list`
# shows (mujoco:euler, simbody:semi-explicit-euler, ...), so that a new
# engine is included with no change here.
first_order=$("$bin/modalbench" list | awk '$1 ~ /^[a-z0-9_]+:[a-z0-9_-]+$/ && /\(order 1\)$/ {
  split($1, ev, ":"); if (!(ev[1] in seen)) { seen[ev[1]] = 1; print $1 } }')
for ev in $first_order; do
  dir="$out/frf/${ev/:/-}"
  "$bin/modalbench" frf --engine "$ev" --scenario forced --set F0=0.05 --jobs "$jobs" \
    --out "$dir" 2>>"$out/frf.log"
  frf_dirs+=("$dir")
done
frf_s=$(seconds_since "$t")

# 4. The stability boundary of every variant on every scenario the sweep ran
#    (read from its job folders, <variant>__<scenario>__dt<dt>), each over
#    its scenario's full duration (docs/stability.md says what a cheaper
#    search would trade). Into the sweep's folder, where the report reads it
#    (as sweep --stability writes it). Each scenario's time goes to
#    stability-times.txt.
t=$(now_ms)
mkdir -p "$out/sweep/stability"
scenarios=$(find "$out/sweep" -mindepth 1 -maxdepth 1 -type d -name '*__*__dt*' -printf '%f\n' |
  awk -F'__' '!seen[$2]++ { print $2 }')
for s in $scenarios; do
  ts=$(now_ms)
  "$bin/modalbench" stability --engine '*:*' --scenario "$s" --jobs "$jobs" \
    --out "$out/sweep/stability/$s" >"$out/stability-$s.txt"
  echo "$s $(seconds_since "$ts") s" >>"$out/stability-times.txt"
done
stability_s=$(seconds_since "$t")

# 5. The report.
t=$(now_ms)
"$bin/modalbench" report "$out/sweep" --bench "$out/bench.json" --frf "${frf_dirs[@]}" \
  --out "$out/report"
report_s=$(seconds_since "$t")

echo "report.sh: sweep ${sweep_s} s, benchmark ${bench_s} s, frequency response ${frf_s} s," \
  "stability ${stability_s} s, report ${report_s} s;" \
  "$(seconds_since "$start") s in all"
echo "report.sh: the report is $out/report/index.html (and README.md beside it)"
