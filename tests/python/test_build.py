"""build_roadmap: the tool's options and defaults (the same bytes), its figures, the progress
callback, errors, and the GIL released while it works."""
import re
import threading
import time

import pytest

import voxroad
from conftest import TB3, cli_error, run_cli

# `voxroad build` flag -> build_roadmap keyword.
FLAGS = {
    "--robot-radius": "robot_radius_m",
    "--mode": "mode",
    "--centre-repair-expansions": "centre_repair_expansions",
    "--centre-goal": "centre_goal",
    "--tile-voxels": "tile_voxels",
    "--threads": "threads",
}


def python_defaults():
    """The keyword defaults of build_roadmap, from its signature line."""
    signature = voxroad.build_roadmap.__doc__.splitlines()[0]
    return dict(re.findall(r"(\w+): [\w.\[\]]+ = ([^,)]+)", signature))


def test_defaults_are_the_tools():
    help_text = run_cli("build", "--help")
    defaults = python_defaults()
    for flag, keyword in FLAGS.items():
        found = re.search(re.escape(flag) + r" \w+=(\S+)", help_text)
        assert found, flag
        tool_value = found.group(1)
        if keyword == "mode":
            assert defaults[keyword].strip("'") == tool_value
        else:
            assert float(defaults[keyword]) == float(tool_value), (flag, defaults[keyword])
    # The options the tool prints no default for.
    assert defaults["max_expansions"] == "60"
    assert defaults["centre_repair"] == "True"
    assert defaults["min_free_volume_m3"] == "0.0"
    assert defaults["min_free_area_m2"] == "0.0"
    assert defaults["robot_box_m"] == defaults["robot_cylinder_m"] == "None"


@pytest.mark.parametrize(
    "flags, keywords",
    [
        ([], {}),
        (
            ["--robot-radius", "0.1", "--mode", "legacy", "-n", "30", "--centre-goal", "0.99"],
            dict(robot_radius_m=0.1, mode="legacy", max_expansions=30, centre_goal=0.99),
        ),
        (
            ["--robot-cylinder", "0.1", "0.3", "--no-centre-repair", "--tile-voxels", "64",
             "--min-free-volume", "0.05"],
            dict(robot_cylinder_m=(0.1, 0.3), centre_repair=False, tile_voxels=64,
                 min_free_volume_m3=0.05),
        ),
    ],
)
def test_same_bytes_as_the_tool(tmp_path, flags, keywords):
    run_cli("build", TB3, "-o", tmp_path / "cli.vrm", "-q", *flags)
    roadmap = voxroad.build_roadmap(voxroad.read_map(str(TB3)), **keywords)
    roadmap.save(str(tmp_path / "py.vrm"))
    assert (tmp_path / "cli.vrm").read_bytes() == (tmp_path / "py.vrm").read_bytes()


def test_2d_map_and_its_area_option(tmp_path):
    run_cli("build", TB3, "--2d", "--min-free-area", "0.5", "-o", tmp_path / "cli.vrm", "-q")
    grid = voxroad.read_map(str(TB3), planar=True)
    roadmap = voxroad.build_roadmap(grid, min_free_area_m2=0.5)
    assert roadmap.is_planar and roadmap.dimension == 2
    roadmap.save(str(tmp_path / "py.vrm"))
    assert (tmp_path / "cli.vrm").read_bytes() == (tmp_path / "py.vrm").read_bytes()


def test_build_stats_are_the_tools(tmp_path):
    import json

    run_cli("build", TB3, "-o", tmp_path / "cli.vrm", "--json", tmp_path / "cli.json", "-q")
    tool = json.loads((tmp_path / "cli.json").read_text())
    stats = voxroad.build_roadmap(voxroad.read_map(str(TB3))).build_stats
    for key in ("status", "regions", "cover_regions", "bridge_regions", "edges",
                "grid_coverage", "centre_coverage", "graph_components", "free_components",
                "tiles", "tile_voxels"):
        assert stats[key] == tool[key], key
    assert stats["status"] == "ok"
    assert stats["total_ms"] > 0


def test_option_errors_carry_the_tools_messages(tmp_path):
    grid = voxroad.read_map(str(TB3))
    for flags, keywords in [
        (["--centre-goal", "1.5"], dict(centre_goal=1.5)),
        (["--centre-repair-expansions", "-1"], dict(centre_repair_expansions=-1)),
        (["--mode", "fancy"], dict(mode="fancy")),
    ]:
        message = cli_error("build", TB3, "-o", tmp_path / "x.vrm", "-q", *flags)
        with pytest.raises(ValueError) as error:
            voxroad.build_roadmap(grid, **keywords)
        assert str(error.value) == message
    with pytest.raises(ValueError, match="give one body"):
        voxroad.build_roadmap(grid, robot_radius_m=0.1, robot_box_m=(0.1, 0.1, 0.1))
    with pytest.raises(ValueError, match="min_free_component_m3 is for 3D maps"):
        voxroad.build_roadmap(voxroad.read_map(str(TB3), planar=True), min_free_volume_m3=1.0)


def test_progress_reports_every_stage_and_its_errors_propagate():
    grid = voxroad.read_map(str(TB3))
    seen = []
    voxroad.build_roadmap(grid, progress=lambda stage, fraction: seen.append((stage, fraction)))
    stages = [stage for stage, fraction in seen if fraction == 0.0]
    assert stages == ["inflate", "cover", "graph", "bridges"]
    assert all(0.0 <= fraction <= 1.0 for _, fraction in seen)

    def fail(stage, fraction):
        raise KeyError("stop " + stage)

    with pytest.raises(KeyError, match="stop inflate"):
        voxroad.build_roadmap(grid, progress=fail)


def test_a_map_without_free_space_warns():
    import numpy as np

    full = voxroad.OccupancyGrid.from_numpy(np.ones((4, 4, 4), dtype=bool), 0.1)
    with pytest.warns(RuntimeWarning, match="no free voxel"):
        roadmap = voxroad.build_roadmap(full)
    assert len(roadmap) == 0 and roadmap.build_stats["status"] == "no_free_space"


def test_the_gil_is_released_during_a_build():
    """The main thread counts while another thread builds; the build's progress callback (which
    takes the GIL) records the count when the cover starts and ends. With the GIL held through
    the cover, the count could not move in between."""
    grid = voxroad.forest_map()
    ticks = [0]
    at = {}
    done = threading.Event()

    def progress(stage, fraction):
        if stage == "cover" and fraction in (0.0, 1.0):
            at[fraction] = ticks[0]

    def build():
        try:
            voxroad.build_roadmap(grid, threads=1, progress=progress)
        finally:
            done.set()

    worker = threading.Thread(target=build)
    worker.start()
    while not done.is_set():
        ticks[0] += 1
    worker.join()
    assert set(at) == {0.0, 1.0}
    # The cover takes about 0.2 s; the main thread counts millions a second.
    assert at[1.0] - at[0.0] > 10000, at
