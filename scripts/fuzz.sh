#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang, -fsanitize=fuzzer,address,undefined) into
# build-fuzz/ and runs each for a while. Exits non-zero if any target finds a crash, a
# sanitizer report or a broken invariant; the input that did it is left in
# build-fuzz/artifacts/<target>/ (re-run it: build-fuzz/tests/fuzz/<target> FILE).
#   scripts/fuzz.sh [--seconds N] [TARGET...]     N seconds of fuzzing per target (default 60)
# Corpora grow in build-fuzz/corpus/<target>/ across runs, seeded from tests/fuzz/corpus/.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=60
targets=()
while (($#)); do
  case "$1" in
    --seconds) seconds="${2:?--seconds needs a number}"; shift 2 ;;
    --seconds=*) seconds="${1#*=}"; shift ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: --seconds needs a whole number" >&2; exit 2; }
((${#targets[@]})) || targets=(fuzz_settings fuzz_frame fuzz_cli fuzz_gltf fuzz_metar fuzz_weather_update fuzz_flight)

# Longest input worth mutating, per target: a settings struct or 64 (index, value) pairs;
# one frame record (181 bytes, see fuzz_frame.cpp); a command line; a small glTF file.
declare -A max_len=([fuzz_settings]=640 [fuzz_frame]=181 [fuzz_cli]=1024 [fuzz_gltf]=4096 [fuzz_metar]=1024 [fuzz_weather_update]=4096 [fuzz_flight]=2048)

scripts/install-deps.sh
build_dir=build-fuzz
start=$(date +%s)
if [[ ! -f "$build_dir/build.ninja" ]]; then
  CC=clang CXX=clang++ cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCSK_FUZZ=ON -DCSK_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build_dir" --parallel "$(nproc)" --target "${targets[@]}"
echo "fuzz: build $(( $(date +%s) - start )) s"

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"

# One target's run: its line of the summary in $build_dir/fuzz-<target>.line, and on a
# finding the end of its log on stderr and "FAILED" in that line.
fuzz_one() {
  local t="$1"
  local corpus="$build_dir/corpus/$t" artifacts="$build_dir/artifacts/$t" seeds="tests/fuzz/corpus/${t#fuzz_}"
  mkdir -p "$corpus" "$artifacts"
  local log="$build_dir/fuzz-$t.log"
  local dirs=("$corpus")
  [[ -d "$seeds" ]] && dirs+=("$seeds")
  local t_start rc execs rate units line
  t_start=$(date +%s)
  set +e
  # -print_final_stats prints stat::number_of_executed_units; -timeout: one input may take
  # at most 10 s (a hang is a finding too).
  "$build_dir/tests/fuzz/$t" -max_total_time="$seconds" -max_len="${max_len[$t]:-1024}" -timeout=10 \
    -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$artifacts/" "${dirs[@]}" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  # Stopped by a finding: no final stats; the last status line has the count so far.
  [[ -n "$execs" ]] || execs=$(sed -n 's/^#\([0-9][0-9]*\)[[:space:]].*/\1/p' "$log" | tail -n 1)
  units=$(find "$corpus" -type f | wc -l)
  line="$t: ${execs:-?} executions (${rate:-?}/s), corpus $units, $(( $(date +%s) - t_start )) s"
  if ((rc != 0)); then
    line+=", FAILED (exit $rc)"
    { echo "---- $t: last lines of $log"
      grep -v -E '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|RELOAD)' "$log" | tail -n 60; } >&2
  fi
  echo "fuzz: $line"
  echo "$line" >"$build_dir/fuzz-$t.line"
}

# Each target is one process on one core: as many at a time as there are cores (the CI
# machine's two run the seven in four rounds instead of seven).
jobs_at_once=$(nproc)
running=0
for t in "${targets[@]}"; do
  rm -f "$build_dir/fuzz-$t.line"
  fuzz_one "$t" &
  running=$((running + 1))
  if ((running >= jobs_at_once)); then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true

failed=()
summary=()
for t in "${targets[@]}"; do
  line=$(cat "$build_dir/fuzz-$t.line" 2>/dev/null || echo "$t: no result (the run itself failed)")
  summary+=("$line")
  [[ "$line" == *FAILED* || "$line" == *"no result"* ]] && failed+=("$t")
done

echo "fuzz: summary (${seconds} s per target)"
printf '  %s\n' "${summary[@]}"
if ((${#failed[@]})); then
  echo "fuzz: FAILED: ${failed[*]}; reproducers in $build_dir/artifacts/" >&2
  exit 1
fi
