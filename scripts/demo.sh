#!/usr/bin/env bash
# Builds the voxroad command-line tool and runs the main job on the built-in forest map:
# `voxroad build` (cover, exact region graph, roadmap file), then `voxroad reachable` on it.
# Extra arguments are passed to `voxroad build`, e.g. `bash scripts/demo.sh --robot-radius 0.3`.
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

# The main job on the built-in forest map: cover the free space with shape-aware regions, build
# the exact region graph and save the roadmap; then answer a reachability query on it.
OUT="${BUILD}/forest.vrm"
"${BUILD}/apps/voxroad" build -o "${OUT}" "$@"
exec "${BUILD}/apps/voxroad" reachable "${OUT}" --from 3 6 6 --to 47 6 6
