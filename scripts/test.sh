#!/usr/bin/env bash
# Installs dependencies, builds voxroad (Release) and runs every test with ctest.
#
# Environment:
#   VOXROAD_BUILD_DIR   build directory (default: <repo>/build; a relative path is taken from
#                       the current directory)
#   VOXROAD_CMAKE_ARGS  extra CMake arguments (CI: -DVOXROAD_WARNINGS_AS_ERRORS=ON)
# Exits with ctest's status.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${VOXROAD_BUILD_DIR:-${ROOT}/build}"
JOBS="$(nproc 2>/dev/null || echo 2)"

bash "${ROOT}/scripts/setup.sh"

CONFIGURE=(-S "${ROOT}" -B "${BUILD}" -DCMAKE_BUILD_TYPE=Release ${VOXROAD_CMAKE_ARGS:-})
if command -v ccache >/dev/null 2>&1; then
  CONFIGURE+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

cmake "${CONFIGURE[@]}"
cmake --build "${BUILD}" --parallel "${JOBS}"

cd "${BUILD}"
status=0
ctest --output-on-failure -j"${JOBS}" || status=$?
bash "${ROOT}/scripts/skip_summary.sh" "${BUILD}"
exit "${status}"
