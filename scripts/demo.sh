#!/usr/bin/env bash
# Builds the voxroad command-line tool and runs the Safe Corridor demo: `voxroad corridor` on
# the built-in generated forest map (no map argument), printing the paper's Table I metrics.
# Extra arguments are passed to `voxroad corridor`, e.g. `bash scripts/demo.sh --help`.
#
# Environment:
#   VOXROAD_BUILD_DIR   build directory (default: <repo>/build, shared with scripts/test.sh)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${VOXROAD_BUILD_DIR:-${ROOT}/build}"
JOBS="$(nproc 2>/dev/null || echo 2)"

bash "${ROOT}/scripts/setup.sh"

CONFIGURE=(-S "${ROOT}" -B "${BUILD}" -DCMAKE_BUILD_TYPE=Release -DVOXROAD_BUILD_APPS=ON)
if command -v ccache >/dev/null 2>&1; then
  CONFIGURE+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

cmake "${CONFIGURE[@]}"
cmake --build "${BUILD}" --target voxroad --parallel "${JOBS}"

exec "${BUILD}/apps/voxroad" corridor "$@"
