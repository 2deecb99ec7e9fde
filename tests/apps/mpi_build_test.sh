#!/usr/bin/env bash
# voxroad-mpi against the single-process build: the same bytes for 2 and 3 ranks and 1 or 2
# threads per rank, on forest maps of several seeds, the shipped floor plan and (when present)
# two shared maps; the figures name the ranks; a rank that fails ends the job, names itself and
# the tile, and leaves no output.
#   mpi_build_test.sh VOXROAD VOXROAD_MPI SHARED_MAPS_DIR PROJECT_MAPS_DIR WORK_DIR
set -euo pipefail
tool=$1 mpi_tool=$2 shared=$3 maps=$4 work=$5
mkdir -p "${work}" && cd "${work}"
# CI runs as root; two cores run three ranks.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { local n=$1; shift; mpirun --oversubscribe --bind-to none -n "${n}" "${mpi_tool}" "$@"; }

cases=0
same_bytes() {  # NAME MAP_ARGS...
  local name=$1; shift
  "${tool}" build "$@" --threads 1 -o "${name}.vrm" -q > /dev/null
  for layout in "2 1" "3 1" "2 2"; do
    read -r ranks threads <<< "${layout}"
    mpi "${ranks}" build "$@" --threads "${threads}" -o "${name}_${ranks}x${threads}.vrm" -q \
      --json "${name}_${ranks}x${threads}.json" > "${name}_${ranks}x${threads}.txt"
    cmp "${name}.vrm" "${name}_${ranks}x${threads}.vrm" ||
      { echo "FAIL: ${name}: ${ranks} ranks x ${threads} threads differ from the build"; exit 1; }
    grep -q "^ranks: ${ranks} (tiles per rank:" "${name}_${ranks}x${threads}.txt" ||
      { echo "FAIL: ${name}: no ranks line"; cat "${name}_${ranks}x${threads}.txt"; exit 1; }
    python3 - "${name}_${ranks}x${threads}.json" "${ranks}" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["ranks"] == int(sys.argv[2]), j["ranks"]
assert len(j["tiles_per_rank"]) == j["ranks"], j["tiles_per_rank"]
assert sum(j["tiles_per_rank"]) == j["tiles"], (j["tiles_per_rank"], j["tiles"])
PY
  done
  cases=$((cases + 1))
  echo "same bytes: ${name} ($*)"
}

same_bytes forest1 --forest-seed 1 --tile-voxels 32
same_bytes forest_untiled --forest-seed 3              # one tile: the other ranks get no map
same_bytes forest_two_tiles --forest-seed 4 --tile-voxels 100   # fewer tiles than ranks
same_bytes forest2 --forest-seed 2 --tile-voxels 24 --robot-radius 0.3
same_bytes tb3 "${maps}/tb3_sandbox.yaml" --tile-voxels 64
if [[ -d "${shared}" ]]; then
  same_bytes small_house "${shared}/floorplans/aws_small_house/map.yaml" --tile-voxels 64
  same_bytes maze "${shared}/octomap/upo_heuristic_planners/maze.bt" --tile-voxels 32
else
  echo "shared maps not found (${shared}): 2 cases skipped"
fi

# A job that fails must end, within a bound (Open MPI's own abort path could hang mpirun).
failing_mpi() {  # EXPECTED_CODE OUT ARGS...
  local expected=$1 out=$2; shift 2
  local code=0
  timeout 120 mpirun --oversubscribe --bind-to none -n 2 "${mpi_tool}" "$@" > "${out}" 2>&1 ||
    code=$?
  [[ ${code} -ne 124 ]] || { echo "FAIL: the failing job did not end in 120 s: $*"; exit 1; }
  [[ ${code} -eq ${expected} ]] ||
    { echo "FAIL: exit code ${code}, expected ${expected}: $*"; cat "${out}"; exit 1; }
}

# Bad input on every rank: rank 0 says what, exit code 2, no output.
failing_mpi 2 bad.txt build --mode fancy -o bad.vrm -q
grep -q "voxroad-mpi: error: mode: expected 'legacy' or 'shape_aware', got 'fancy'" bad.txt ||
  { echo "FAIL: the bad option is not named"; cat bad.txt; exit 1; }
[[ ! -e bad.vrm ]] || { echo "FAIL: a failed job left bad.vrm"; exit 1; }

rm -f failed.vrm
VOXROAD_MPI_TEST_FAIL_TILE=5 failing_mpi 1 failed.txt build --tile-voxels 32 --threads 1 \
  -o failed.vrm -q
grep -Eq "voxroad-mpi: rank [01]: error: tile 5: failure asked for" failed.txt ||
  { echo "FAIL: the failure does not name the rank and the tile"; cat failed.txt; exit 1; }
[[ ! -e failed.vrm ]] || { echo "FAIL: a failed job left failed.vrm"; exit 1; }
ls failed.vrm.* > /dev/null 2>&1 && { echo "FAIL: a failed job left a temporary file"; exit 1; }
echo "ok: ${cases} maps, same bytes on 2 and 3 ranks; a failing rank ends the job"
