#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang, ASan and UBSan, and runs each for a
# bounded time over its committed corpus (tests/fuzz/corpus/<target>). New inputs go to a
# scratch directory, not into the repository; a crash writes its input to build/fuzz/crashes and
# fails the run. Usage: scripts/fuzz.sh [seconds per target, default 30] [targets...]
# Set FUZZ_MERGE=1 to merge what a run found into the committed corpus (for a longer local run).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-30}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(ply obj pcd detector image)
JOBS=${JOBS:-2}

if ! command -v clang++ >/dev/null || ! clang++ -fsanitize=fuzzer -x c++ - -o /dev/null \
     <<<'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' 2>/dev/null; then
  echo "fuzz: installing clang and libFuzzer"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-dev
fi

export CMAKE_POLICY_VERSION_MINIMUM=3.5
CC=clang CXX=clang++ cmake -S . -B build/fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPOSEMOTION_FUZZ=ON >/dev/null
cmake --build build/fuzz -j "$JOBS" --target "${TARGETS[@]/#/fuzz_}"

mkdir -p build/fuzz/crashes
status=0
printf '%-10s %10s %10s %8s %8s %s\n' target executions exec/s cov ft result
for t in "${TARGETS[@]}"; do
  corpus=tests/fuzz/corpus/$t
  scratch=build/fuzz/new/$t
  mkdir -p "$corpus" "$scratch"
  log=build/fuzz/$t.log
  if ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     "build/fuzz/fuzz_$t" -max_total_time="$SECONDS_PER_TARGET" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix=build/fuzz/crashes/"$t"- -print_final_stats=1 "$scratch" "$corpus" >"$log" 2>&1; then
    result=ok
  else
    result="FAILED (see $log)"; status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1 || true)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1 || true)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  printf '%-10s %10s %10s %8s %8s %s\n' "$t" "${runs:-?}" "${speed:-?}" "${cov:-?}" "${ft:-?}" "$result"
  if [ "${FUZZ_MERGE:-0}" = 1 ]; then
    "build/fuzz/fuzz_$t" -merge=1 -max_len=4096 "$corpus" "$scratch" >/dev/null 2>&1
  fi
done
exit $status
