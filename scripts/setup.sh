#!/usr/bin/env bash
# Installs the Debian 12 packages that voxroad needs to build, test and run its demo.
#
# Idempotent: when every package is already installed (checked with dpkg-query, no network),
# it does nothing. Otherwise it runs 'apt-get update' and 'apt-get install' non-interactively,
# as root, or through sudo when run as another user.
#
# Environment:
#   VOXROAD_SETUP_SKIP   space-separated group names (see below) not to install, e.g. "dev".
set -euo pipefail

# ---- Package list --------------------------------------------------------------------------
# PACKAGES is the one list of Debian packages to install. It is built from named groups, one
# 'group NAME pkg...' line each; to add a group (e.g. 'group ompl libompl-dev'), add one line.
# A group named in VOXROAD_SETUP_SKIP is left out.
PACKAGES=()
group() {
  local name=$1
  shift
  case " ${VOXROAD_SETUP_SKIP:-} " in
    *" ${name} "*) return 0 ;;
  esac
  PACKAGES+=("$@")
}

group toolchain build-essential cmake ccache pkg-config                # compiler, build tools
group core      libeigen3-dev zlib1g-dev libdeflate-dev                # voxroad::core, io, roadmap files
group tests     libgtest-dev libgmock-dev libbenchmark-dev libcgal-dev # tests/, benchmarks, exact checks
group apps      libboost-graph-dev nlohmann-json3-dev libcli11-dev     # graph, JSON, apps/ CLI
group dev       clang-format                                           # formatting (.clang-format)
group fuzz      clang libclang-rt-14-dev                               # libFuzzer targets (scripts/fuzz.sh)
group io        libpng-dev libyaml-cpp-dev                             # voxroad::io PNG floor plans, map_server yaml
# Optional readers, the planner and the browser test:
group ompl      libompl-dev                                            # voxroad::ompl planner
group io-ext    liboctomap-dev libpcl-dev libassimp-dev                # io_octomap, io_pcl, io_mesh readers
group browser   chromium                                               # html export test (headless)
group python    pybind11-dev python3-dev python3-numpy python3-pytest python3-yaml # the Python module and its tests
group mpi       libopenmpi-dev openmpi-bin                             # voxroad-mpi, the build on MPI ranks

if [[ ${#PACKAGES[@]} -eq 0 ]]; then
  echo "setup.sh: no packages selected (VOXROAD_SETUP_SKIP='${VOXROAD_SETUP_SKIP:-}')"
  exit 0
fi

# ---- Fast path: everything installed already -----------------------------------------------
all_installed() {
  local status
  # Unknown packages make dpkg-query fail; they then count as missing.
  status=$(dpkg-query -W -f='${Status}\n' "${PACKAGES[@]}" 2>/dev/null) || return 1
  [[ $(grep -c '^install ok installed$' <<<"${status}") -eq ${#PACKAGES[@]} ]]
}

if command -v dpkg-query >/dev/null 2>&1 && all_installed; then
  echo "setup.sh: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

# ---- Install -----------------------------------------------------------------------------------
if ! command -v apt-get >/dev/null 2>&1; then
  echo "setup.sh: apt-get not found; install these packages by hand: ${PACKAGES[*]}" >&2
  exit 1
fi

SUDO=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "setup.sh: must run as root (or with sudo installed) to apt-get install: ${PACKAGES[*]}" >&2
    exit 1
  fi
fi

export DEBIAN_FRONTEND=noninteractive
APT_OPTS=(-y -q -o DPkg::Lock::Timeout=300)

echo "setup.sh: installing ${PACKAGES[*]}"
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get "${APT_OPTS[@]}" update
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get "${APT_OPTS[@]}" install \
  --no-install-recommends "${PACKAGES[@]}"

if ! all_installed; then
  echo "setup.sh: some packages are still not installed after apt-get install" >&2
  exit 1
fi
echo "setup.sh: done"
