#!/usr/bin/env bash
# CI build variants beyond the native build of scripts/test.sh (.ci/run calls this after it).
# Each variant configures its own tree (build-<variant>), builds only the targets its tests need
# and runs those tests; the native build already runs the whole suite, so each variant runs the
# subset its build can break:
#
#   v3        -march=x86-64-v3 (AVX2 + FMA; NAVMC_NATIVE=OFF), warnings as errors. The AVX2
#             backend of the filter's packet kernels (src/filter/simd/) and Eigen's AVX2 paths:
#             the filter tests (structured covariance step = dense form, dense-reference filter
#             agreement, measurement Jacobians, NEES helpers, no allocation) and the run engine
#             (run_single_run_test). Skipped, with a message, on a CPU without x86-64-v3.
#   portable  NAVMC_NATIVE=OFF (x86-64 baseline, SSE2), warnings as errors. The generic backend;
#             the same tests as v3.
#   asan      AddressSanitizer + UndefinedBehaviorSanitizer (NAVMC_ENABLE_SANITIZERS=ON),
#             RelWithDebInfo at -O1 with assertions on (Eigen's index checks too), native -march.
#             The fast unit tests of the core and montecarlo libraries: every test except the
#             labels slow, consistency, interop, install and cli (minutes under ASan: the Monte
#             Carlo statistics and the spawned navmc executable are covered by the native
#             build), the analysis tests (HDF5 reading, covered natively) and
#             filter_no_alloc_test (it replaces malloc, which ASan owns). Any sanitizer report fails the test.
#
# Usage: bash scripts/test-variants.sh [v3] [portable] [asan]   (default: all three, in order)
# Extra CMake arguments for every variant: NAVMC_VARIANT_CMAKE_ARGS (e.g. a compiler launcher).
set -euo pipefail
cd "$(dirname "$0")/.."

jobs=$(nproc)
variants=("$@")
[[ ${#variants[@]} -eq 0 ]] && variants=(v3 portable asan)
read -r -a extra_args <<< "${NAVMC_VARIANT_CMAKE_ARGS:-}"
simd_tests='^(filter_.*|run_single_run_test)$'

cpu_supports_v3() {
  # glibc's loader knows the x86-64 micro-architecture levels the CPU supports.
  local ldso
  for ldso in /lib64/ld-linux-x86-64.so.2 /lib/x86_64-linux-gnu/ld-linux-x86-64.so.2; do
    if [[ -x $ldso ]] && "$ldso" --help 2>/dev/null | grep -q 'x86-64-v3 (supported'; then
      return 0
    fi
  done
  # Fallback: the CPU flags x86-64-v3 adds to v2 (LZCNT left out: some hypervisors do not list
  # its flag, abm, for CPUs that have it).
  local f flags
  flags=$(grep -m1 '^flags' /proc/cpuinfo 2>/dev/null || true)
  for f in avx avx2 bmi1 bmi2 f16c fma movbe xsave; do
    [[ " $flags " == *" $f "* ]] || return 1
  done
}

configure() {  # configure <dir> <cmake args...>
  local dir=$1
  shift
  mkdir -p "$dir"
  cmake -S . -B "$dir" -DNAVMC_BUILD_BENCHMARKS=OFF "${extra_args[@]}" "$@" \
    > "$dir/configure.log" 2>&1 || { cat "$dir/configure.log"; return 1; }
}

# Build the executables of the tests ctest selects with the given arguments (one target,
# navmc_test_subset, so that they compile in parallel), then run those tests.
build_and_test() {  # build_and_test <dir> <ctest selection args...>
  local dir=$1
  shift
  local tests
  mapfile -t tests < <(ctest --test-dir "$dir" -N "$@" | sed -n 's/^ *Test *#[0-9]*: //p')
  [[ ${#tests[@]} -gt 0 ]] || { echo "no tests selected in $dir"; return 1; }
  echo "== $dir: ${#tests[@]} tests: ${tests[*]}"
  local subset
  subset=$(IFS=';'; echo "${tests[*]}")
  cmake -S . -B "$dir" "-DNAVMC_TEST_SUBSET=$subset" >> "$dir/configure.log" 2>&1 \
    || { cat "$dir/configure.log"; return 1; }
  cmake --build "$dir" -j"$jobs" --target navmc_test_subset
  ctest --test-dir "$dir" --output-on-failure -j"$jobs" "$@"
}

summary=()
for v in "${variants[@]}"; do
  start=$(date +%s)
  case $v in
    v3)
      if ! cpu_supports_v3; then
        echo "== v3: SKIPPED: this CPU does not support x86-64-v3 (AVX2, FMA, BMI2, ...)"
        summary+=("v3: skipped (CPU lacks x86-64-v3)")
        continue
      fi
      configure build-v3 -DCMAKE_BUILD_TYPE=Release -DNAVMC_NATIVE=OFF -DNAVMC_WERROR=ON \
        -DCMAKE_CXX_FLAGS=-march=x86-64-v3
      build_and_test build-v3 -R "$simd_tests"
      ;;
    portable)
      configure build-portable -DCMAKE_BUILD_TYPE=Release -DNAVMC_NATIVE=OFF -DNAVMC_WERROR=ON
      build_and_test build-portable -R "$simd_tests"
      ;;
    asan)
      configure build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" \
        -DNAVMC_ENABLE_SANITIZERS=ON -DNAVMC_WERROR=ON
      ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1} \
        build_and_test build-asan -LE 'slow|consistency|interop|install|cli' \
        -E '^(analysis_.*|filter_no_alloc_test)$'
      ;;
    *)
      echo "unknown variant '$v' (v3, portable, asan)"
      exit 2
      ;;
  esac
  summary+=("$v: passed in $(($(date +%s) - start)) s (build + tests)")
done
printf '%s\n' "== variants:" "${summary[@]}"
