"""Fixtures of the Python module's tests: the voxroad tool (to compare with), the project's maps
and roadmaps built once per session. Run by ctest (test `python_module`), which sets
PYTHONPATH to the build's python folder and VOXROAD_CLI to the tool."""
import os
import re
import subprocess
from pathlib import Path

import pytest

import voxroad

PROJECT_DIR = Path(__file__).resolve().parents[2]
MAPS_DIR = PROJECT_DIR / "maps"
TB3 = MAPS_DIR / "tb3_sandbox.yaml"


def cli_path():
    path = os.environ.get("VOXROAD_CLI")
    if not path:
        pytest.skip("VOXROAD_CLI (the voxroad tool) is not set")
    return path


def run_cli(*args, cwd=None, expect=0):
    """Runs the tool; returns its output (stdout + stderr), asserting its exit code."""
    done = subprocess.run(
        [cli_path(), *map(str, args)], cwd=cwd, capture_output=True, text=True, check=False
    )
    output = done.stdout + done.stderr
    assert done.returncode == expect, output
    return output


def cli_error(*args, cwd=None):
    """The message of a command that fails with bad input (exit 2), without 'voxroad: error: '."""
    output = run_cli(*args, cwd=cwd, expect=2)
    found = re.search(r"voxroad: error: (.*)", output)
    assert found, output
    return found.group(1).strip()


@pytest.fixture(scope="session")
def forest_files(tmp_path_factory):
    """The built-in forest map's roadmap, built by the tool and by the module, and saved."""
    folder = tmp_path_factory.mktemp("forest")
    run_cli("build", "-o", folder / "cli.vrm", "-q")
    roadmap = voxroad.build_roadmap(voxroad.forest_map())
    roadmap.save(str(folder / "py.vrm"))
    return folder, roadmap


@pytest.fixture(scope="session")
def forest(forest_files):
    return forest_files[1]


@pytest.fixture(scope="session")
def forest_vrm(forest_files):
    return forest_files[0] / "cli.vrm"
