#!/usr/bin/env bash
# Builds the fuzz targets (clang, libFuzzer, ASan + UBSan) in their own build folder and runs each
# for FUZZ_S seconds (the first argument) from its seed corpus, with the random seed FUZZ_SEED
# (1 by default, so that CI's pass repeats the one run here). Exits non-zero on any crash, leak,
# timeout or out-of-memory, leaving the reproducer in the build folder.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
build=${FUZZ_BUILD_DIR:-build-fuzz}
cxx=$(command -v clang++-19 || command -v clang++ || true)
if [ -z "$cxx" ]; then
  echo "fuzz: no clang++ (run deploy/install-deps.sh)" >&2
  exit 2
fi
cmake -S . -B "$build" -DRFGRASP_FUZZ=ON -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j"${JOBS:-2}"
# Symbolized stack traces in the logs.
export ASAN_SYMBOLIZER_PATH=${ASAN_SYMBOLIZER_PATH:-$(command -v llvm-symbolizer-19 || command -v llvm-symbolizer || true)}
status=0
passed=0
failed=0
for target in http_request codecs cell_config scenario_yaml epc event_id_query rtde robotiq_status llrp; do
  work="$build/corpus/$target"
  mkdir -p "$work" "$build/artifacts"
  echo "fuzz: $target for ${seconds} s"
  if ! "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 \
        -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/artifacts/$target-" \
        "$work" "fuzz/corpus/$target" 2>"$build/$target.log"; then
    echo "fuzz: $target FAILED; see $build/$target.log and $build/artifacts/" >&2
    tail -40 "$build/$target.log" >&2
    status=1
    failed=$((failed + 1))
  else
    passed=$((passed + 1))
  fi
  grep -E "^stat::(number_of_executed_units|peak_rss_mb)|cov: " "$build/$target.log" | tail -3 | sed "s/^/fuzz: $target: /"
done
echo "fuzz: $passed passed, $failed failed"
exit $status
