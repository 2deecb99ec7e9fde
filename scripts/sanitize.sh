#!/usr/bin/env bash
# Builds voxroad's tests with a sanitizer in its own build directory and runs them.
#
#   bash scripts/sanitize.sh asan   # AddressSanitizer + UndefinedBehaviorSanitizer: every test
#                                   # but the installed-package test and the browser test
#   bash scripts/sanitize.sh tsan   # ThreadSanitizer: the test programs of the multi-threaded
#                                   # parts (thread pool, distance transform, cover, region
#                                   # graph, roadmap build)
#
# Environment: VOXROAD_BUILD_DIR (default <repo>/build) gets the suffix -asan or -tsan.
# Exits non-zero when a test fails or a sanitizer reports an error.
set -euo pipefail

MODE="${1:-}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${VOXROAD_BUILD_DIR:-${ROOT}/build}-${MODE}"
JOBS="$(nproc 2>/dev/null || echo 2)"

case "${MODE}" in
  asan) FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" ;;
  tsan) FLAGS="-fsanitize=thread" ;;
  *)
    echo "usage: $0 asan|tsan" >&2
    exit 2
    ;;
esac

# -O1 with line tables only: the quickest build whose reports still name files and lines.
CONFIGURE=(-S "${ROOT}" -B "${BUILD}" -DCMAKE_BUILD_TYPE=None
  "-DCMAKE_CXX_FLAGS=-O1 -g1 ${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}"
  "-DCMAKE_SHARED_LINKER_FLAGS=${FLAGS}" "-DCMAKE_MODULE_LINKER_FLAGS=${FLAGS}"
  -DVOXROAD_BUILD_BENCHMARKS=OFF -DVOXROAD_BUILD_PYTHON=OFF -DVOXROAD_BUILD_MPI=OFF)
if command -v ccache >/dev/null 2>&1; then
  CONFIGURE+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake "${CONFIGURE[@]}"

# Sanitizer reports fail the test that triggers them.
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
export LSAN_OPTIONS="suppressions=${ROOT}/scripts/lsan.supp:print_suppressions=0"

if [[ "${MODE}" == asan ]]; then
  cmake --build "${BUILD}" --parallel "${JOBS}"
  cd "${BUILD}"
  ctest --output-on-failure -j"${JOBS}" -LE "consumer|browser" -E "^consumer_find_package$"
else
  TARGETS=(voxroad_geometry_tests voxroad_grid_tests voxroad_cover_tests voxroad_graph_tests
           voxroad_roadmap_tests)
  cmake --build "${BUILD}" --parallel "${JOBS}" --target "${TARGETS[@]}"
  status=0
  for t in "${TARGETS[@]}"; do
    echo "== ${t} (ThreadSanitizer)"
    "${BUILD}/tests/${t}" --gtest_brief=1 || status=1
  done
  exit "${status}"
fi
