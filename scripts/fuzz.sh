#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (AddressSanitizer + UBSan) and runs
# each one, bounded, on a copy of its seed corpus (the source tree is not written).
#
#   bash scripts/fuzz.sh [SECONDS] [RUNS]
#     SECONDS  time per target (default 60); RUNS: stop a target after this many executions
#              too (default: no limit)
#
# A crash, a hang (10 s per input), a leak or an allocation past 1 GiB (2 GiB of RSS) fails the
# run; libFuzzer leaves the input in build-fuzz/artifacts/ (keep it in
# tests/fuzz/regressions/<target>/ once fixed). Environment: VOXROAD_BUILD_DIR (suffix -fuzz),
# VOXROAD_FUZZ_TARGETS (a subset of the targets).
set -euo pipefail

SECONDS_PER_TARGET="${1:-60}"
RUNS="${2:--1}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${VOXROAD_BUILD_DIR:-${ROOT}/build}-fuzz"
JOBS="$(nproc 2>/dev/null || echo 2)"
# VOXROAD_FUZZ_TARGETS: a space-separated list (default: every target).
read -r -a TARGETS <<< "${VOXROAD_FUZZ_TARGETS:-nrrd floorplan movingai csv roadmap_file tile_bytes octomap pointcloud mesh}"

FLAGS="-O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
CONFIGURE=(-S "${ROOT}" -B "${BUILD}" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER=clang++
  "-DCMAKE_CXX_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined"
  -DVOXROAD_BUILD_FUZZERS=ON -DVOXROAD_BUILD_BENCHMARKS=OFF -DVOXROAD_BUILD_APPS=OFF
  -DVOXROAD_BUILD_PYTHON=OFF)
if command -v ccache >/dev/null 2>&1; then
  CONFIGURE+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake "${CONFIGURE[@]}"
cmake --build "${BUILD}" --parallel "${JOBS}" --target "${TARGETS[@]/#/voxroad_fuzz_}"

# Leaks inside third-party libraries (assimp's OBJ importer leaks on some malformed files) are
# theirs; the tool reads meshes in a child process, which returns the memory when it ends.
export LSAN_OPTIONS="suppressions=${ROOT}/scripts/lsan.supp:print_suppressions=0"
mkdir -p "${BUILD}/artifacts"
for t in "${TARGETS[@]}"; do
  rm -f "${BUILD}/artifacts/${t}-"*
  work="${BUILD}/corpus/${t}"
  mkdir -p "${work}"
  cp -n "${ROOT}/tests/fuzz/corpus/${t}/"* "${work}/" 2>/dev/null || true
  echo "== fuzz ${t}: ${SECONDS_PER_TARGET} s"
  (cd "${BUILD}" && "./tests/voxroad_fuzz_${t}" -max_total_time="${SECONDS_PER_TARGET}" \
    -runs="${RUNS}" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 \
    -artifact_prefix="${BUILD}/artifacts/${t}-" "${work}" 2>&1 | grep -aE "^(#[0-9]+ *(DONE|INITED)|Done [0-9]+ runs|stat::number_of_executed_units|==[0-9]+==|SUMMARY)" || true)
  if ls "${BUILD}/artifacts/${t}-"* >/dev/null 2>&1; then
    echo "fuzz.sh: ${t} found inputs that fail: $(ls "${BUILD}/artifacts/${t}-"*)" >&2
    exit 1
  fi
done
echo "fuzz.sh: no crash, hang, leak or oversized allocation in ${#TARGETS[@]} targets"
