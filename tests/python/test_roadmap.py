"""Roadmaps: regions, edges, components, locate and plan identical to the C++ results (the
tool's exports and answers on the same file), corridors, files and errors."""
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

import voxroad
from conftest import TB3, cli_error, run_cli

FROM, TO = (3.0, 6.0, 6.0), (47.0, 6.0, 6.0)
POCKET = (27.15, 3.45, 0.15)  # a sealed pocket of the built-in map


def test_module_roadmap_is_the_tools(forest_files):
    folder, roadmap = forest_files
    assert (folder / "cli.vrm").read_bytes() == (folder / "py.vrm").read_bytes()
    assert roadmap.region_count == len(roadmap) > 1000
    assert roadmap.build_stats["edges"] == roadmap.edge_count


def test_regions_and_edges_are_the_drake_exports(forest_vrm, tmp_path):
    run_cli("export", forest_vrm, "-f", "drake", "-o", tmp_path / "r.yaml")
    regions = yaml.safe_load((tmp_path / "r.yaml").read_text())
    roadmap = voxroad.load_roadmap(str(forest_vrm))
    assert list(regions) == sorted(regions) and len(regions) == len(roadmap)
    polytopes = roadmap.regions()
    for i, name in enumerate(regions):
        A, b = polytopes[i]
        np.testing.assert_array_equal(A, np.array(regions[name]["A"]))
        np.testing.assert_array_equal(b, np.array(regions[name]["b"]))
        assert A.shape == (len(b), 3)
    np.testing.assert_array_equal(roadmap.region(7)[0], polytopes[7][0])

    edges = roadmap.edges()
    exported = json.loads((tmp_path / "r.edges.json").read_text())["edges"]
    forward = [e for e in exported if e["from_index"] < e["to_index"]]
    assert len(forward) == len(edges["i"]) == roadmap.edge_count
    np.testing.assert_array_equal(edges["i"], [e["from_index"] for e in forward])
    np.testing.assert_array_equal(edges["j"], [e["to_index"] for e in forward])
    np.testing.assert_array_equal(edges["witness_m"], [e["witness_m"] for e in forward])
    np.testing.assert_array_equal(edges["radius_m"], [e["overlap_radius_m"] for e in forward])
    np.testing.assert_array_equal(edges["length_m"], [e["length_m"] for e in forward])
    # Each witness lies in both of its polytopes, with its radius.
    for k in range(0, len(forward), 97):
        for region in (edges["i"][k], edges["j"][k]):
            A, b = polytopes[region]
            assert (A @ edges["witness_m"][k] <= b - edges["radius_m"][k] + 1e-9).all()


def test_chebyshev_balls_lie_in_their_regions(forest):
    centres, radii = forest.chebyshev_centres(), forest.chebyshev_radii()
    assert centres.shape == (len(forest), 3) and radii.shape == (len(forest),)
    for i in range(0, len(forest), 53):
        A, b = forest.region(i)
        assert (A @ centres[i] + radii[i] <= b + 1e-9).all()
        assert radii[i] > 0


def test_occupancy_is_the_inflated_map(forest):
    grid = voxroad.forest_map()
    np.testing.assert_array_equal(forest.occupancy().to_numpy(), grid.to_numpy())
    inflated = voxroad.build_roadmap(grid, robot_radius_m=0.3).occupancy().to_numpy()
    assert (inflated >= grid.to_numpy()).all() and inflated.sum() > grid.to_numpy().sum()


def test_reachable_errors_and_2d_area(forest, forest_vrm):
    occupied = (np.argwhere(forest.occupancy().to_numpy() == 1)[0] + 0.5) * 0.3
    for point in ((3, 6, 66), tuple(occupied)):
        message = cli_error("reachable", forest_vrm, "--from", *point)
        with pytest.raises(ValueError) as error:
            forest.reachable(point)
        assert str(error.value) == message.replace("--from", "point")
    plan = voxroad.build_roadmap(voxroad.read_map(str(TB3), planar=True))
    here = plan.reachable((-1.5, -0.5))
    assert "free_area_m2" in here and "free_volume_m3" not in here
    assert here["free_area_m2"] == pytest.approx(here["free_voxels"] * 0.05 ** 2)


def test_components_and_reachable(forest, forest_vrm):
    components = forest.components()
    assert components.shape == (len(forest),)
    assert forest.component_count == len(set(components.tolist()))
    here = forest.reachable(FROM)
    tool = run_cli("reachable", forest_vrm, "--from", *FROM)
    volume = float(re.search(r"reachable free volume ([0-9.]+) m3", tool).group(1))
    assert round(here["free_volume_m3"], 3) == volume
    assert len(here["regions"]) == int(re.search(r"([0-9]+) regions", tool).group(1))
    assert (components[here["regions"]] == here["component"]).all()
    assert forest.reachable(POCKET)["component"] != here["component"]


def test_locate_is_the_tools(forest, forest_vrm):
    rng = np.random.default_rng(4)
    points = rng.uniform((0, 0, 0), (50.1, 12, 12), size=(2000, 3))
    located = forest.locate(points)
    assert located.shape == (2000,) and located.dtype == np.int64
    for k in range(0, 2000, 400):
        holders = forest.locate_all(points[k])
        assert located[k] == (holders[0] if holders else -1)
    for point in (FROM, TO):
        tool = run_cli("locate", forest_vrm, *point)
        assert forest.locate_all(point) == [int(r) for r in re.findall(r"region ([0-9]+):", tool)]
    assert forest.locate([FROM]).tolist() == forest.locate(np.array(FROM)).tolist()
    # Brute force: the lowest region whose polytope holds the point.
    polytopes = forest.regions()
    for k in range(0, 2000, 250):
        inside = [i for i, (A, b) in enumerate(polytopes) if (A @ points[k] <= b + 1e-9).all()]
        assert located[k] == (inside[0] if inside else -1)


def test_plan_is_the_tools(forest, forest_vrm, tmp_path):
    result = forest.plan(FROM, TO)
    assert result.solved and result and result.status == "solved"
    run_cli("plan", forest_vrm, "--from", *FROM, "--to", *TO, "--json", tmp_path / "p.json",
            "--csv", tmp_path / "p.csv")
    tool = json.loads((tmp_path / "p.json").read_text())
    np.testing.assert_array_equal(result.path, np.array(tool["waypoints"]))
    np.testing.assert_array_equal(result.regions, tool["regions"])
    assert result.length_m == tool["length_m"]
    csv = np.loadtxt(tmp_path / "p.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(csv, result.path)
    assert math.isclose(result.length_m, np.linalg.norm(np.diff(result.path, axis=0), axis=1).sum())
    lean = voxroad.load_roadmap(str(forest_vrm))
    np.testing.assert_array_equal(lean.plan(FROM, TO).path, result.path)


def test_straightening_shortens_the_path_in_the_regions(forest, forest_vrm, tmp_path):
    result = forest.plan(FROM, TO)
    inside = forest.plan(FROM, TO, straighten=False)
    np.testing.assert_array_equal(result.region_path, inside.path)
    np.testing.assert_array_equal(result.region_path_regions, inside.regions)
    np.testing.assert_array_equal(inside.region_path, inside.path)
    assert result.length_m <= inside.length_m
    assert (inside.regions >= 0).all()
    run_cli("plan", forest_vrm, "--from", *FROM, "--to", *TO, "--in-regions", "--json",
            tmp_path / "p.json")
    tool = json.loads((tmp_path / "p.json").read_text())
    np.testing.assert_array_equal(inside.path, np.array(tool["waypoints"]))
    np.testing.assert_array_equal(inside.path, np.array(tool["region_path"]))


def test_a_height_band_keeps_the_path_in_it(forest):
    result = forest.plan(FROM, (47.0, 6.0, 6.2), height_band=(5.5, 6.5))
    assert result.solved
    assert ((result.path[:, 2] >= 5.5 - 1e-9) & (result.path[:, 2] <= 6.5 + 1e-9)).all()
    again = forest.plan(FROM, (47.0, 6.0, 6.2), height_band=(5.5, 6.5))
    np.testing.assert_array_equal(again.path, result.path)
    with pytest.raises(ValueError, match=r"^query option height_band_m: expected finite z_lo < z_hi"):
        forest.plan(FROM, TO, height_band=(7.0, 5.0))
    with pytest.raises(ValueError, match=r"goal \(47, 9, 2\) is outside the height band"):
        forest.plan(FROM, (47.0, 9.0, 2.0), height_band=(5.0, 7.0))


def test_a_batch_of_queries_gives_each_querys_plan(forest, forest_vrm, tmp_path):
    rng = np.random.default_rng(5)
    free = np.argwhere(voxroad.forest_map().to_numpy() == 0)
    pairs = [(FROM, TO)] + [
        tuple((free[rng.integers(len(free))] + 0.5) * 0.3 for _ in range(2)) for _ in range(6)
    ]
    rows = ["start_x,start_y,start_z,goal_x,goal_y,goal_z"]
    rows += [",".join(repr(float(c)) for c in (*a, *b)) for a, b in pairs]
    (tmp_path / "q.csv").write_text("\n".join(rows) + "\n")
    out = run_cli("plan", forest_vrm, "--queries", tmp_path / "q.csv", "--json", tmp_path / "b.json")
    batch = json.loads((tmp_path / "b.json").read_text())
    assert batch["summary"]["queries"] == len(pairs) == len(batch["results"])
    assert f"queries: {len(pairs)}, solved {batch['summary']['solved']}" in out
    for (a, b), result in zip(pairs, batch["results"]):
        alone = forest.plan(a, b)
        assert result["status"] == alone.status
        np.testing.assert_array_equal(np.array(result["waypoints"]).reshape(-1, 3), alone.path)


def test_first_plans_from_several_threads_do_not_deadlock(forest_vrm):
    # A fresh process: the module's first numpy arrays are made by threads that released the
    # GIL (pybind11's numpy lookup once deadlocked there).
    script = (
        "import threading, voxroad\n"
        f"rm = voxroad.load_roadmap({str(forest_vrm)!r})\n"
        "ts = [threading.Thread(target=rm.plan, args=((3.0, 6.0, 6.0), (47.0, 9.0, 2.0)))"
        " for _ in range(4)]\n"
        "[t.start() for t in ts]\n[t.join() for t in ts]\nprint('ok')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr


def test_plans_from_several_threads_are_the_plans_of_one(forest):
    import threading

    rng = np.random.default_rng(11)
    free = np.argwhere(forest.occupancy().to_numpy() == 0)
    pairs = [((free[rng.integers(len(free))] + 0.5) * 0.3, (free[rng.integers(len(free))] + 0.5) * 0.3)
             for _ in range(40)]
    alone = []
    for a, b in pairs:
        try:
            alone.append(forest.plan(a, b).path)
        except ValueError:  # a free voxel that no region holds and none can be joined to
            alone.append(None)
    together = [None] * len(pairs)

    def work(first):
        for k in range(first, len(pairs), 4):
            if alone[k] is not None:
                together[k] = forest.plan(*pairs[k]).path

    threads = [threading.Thread(target=work, args=(t,)) for t in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    solved = 0
    for got, want in zip(together, alone):
        if want is not None:
            np.testing.assert_array_equal(got, want)
            solved += 1
    assert solved > 30


def test_export_drake_errors(forest, tmp_path):
    with pytest.raises(ValueError, match="must be ascending without repeats, got 3 after 5"):
        forest.export_drake(str(tmp_path / "r.yaml"), regions=[5, 3])
    with pytest.raises(ValueError, match="region 99999 is not in the roadmap"):
        forest.export_drake(str(tmp_path / "r.yaml"), regions=[99999])
    with pytest.raises(FileNotFoundError) as error:
        forest.export_drake(str(tmp_path / "r.yaml"), edges_path=str(tmp_path / "no" / "e.json"))
    assert error.value.filename == str(tmp_path / "no" / "e.json")
    assert not (tmp_path / "r.yaml").exists()  # the YAML is not written without its edges


def test_no_path_is_a_status(forest):
    result = forest.plan(FROM, POCKET)
    assert not result.solved and result.status == "goal unreachable"
    assert result.path.shape == (0, 3)
    with pytest.raises(ValueError, match="the plan has no path"):
        forest.corridor(result)


def test_bad_ends_carry_the_tools_messages(forest, forest_vrm):
    for start, goal in [((3, 6, 66), TO), (FROM, (-1, 6, 6))]:
        message = cli_error("plan", forest_vrm, "--from", *start, "--to", *goal)
        with pytest.raises(ValueError) as error:
            forest.plan(start, goal)
        assert str(error.value) == message.replace("--from", "start").replace("--to", "goal")
    with pytest.raises(ValueError, match="expected points of 3 coordinates"):
        forest.plan((3, 6), TO)
    with pytest.raises(ValueError, match="heuristic_weight"):
        forest.plan(FROM, TO, heuristic_weight=0.5)


@pytest.mark.parametrize("hops", [0, 1, 2])
def test_corridor_edges_are_the_roadmap_edges_among_its_regions(forest, hops):
    rng = np.random.default_rng(hops)
    edges = forest.edges()
    pairs = set(zip(edges["i"].tolist(), edges["j"].tolist()))
    free = np.argwhere(voxroad.forest_map().to_numpy() == 0)
    checked = 0
    for _ in range(12):
        start = (free[rng.integers(len(free))] + 0.5) * 0.3
        goal = (free[rng.integers(len(free))] + 0.5) * 0.3
        result = forest.plan(start, goal)
        if not result.solved:
            continue
        checked += 1
        corridor = forest.corridor(result, hops=hops)
        ids = corridor.region_ids
        assert (np.diff(ids) > 0).all() and len(corridor) == len(ids) == len(corridor.regions)
        local = {int(r): k for k, r in enumerate(ids)}
        expected = sorted((local[i], local[j]) for i, j in pairs if i in local and j in local)
        assert [tuple(e) for e in corridor.undirected_edges.tolist()] == expected
        assert corridor.edges == sorted(expected + [(v, u) for u, v in expected])
        # The corridor is of the path inside the regions (before the straightening).
        path_regions = {int(r) for r in result.region_path_regions if r >= 0}
        assert {int(ids[k]) for k in np.flatnonzero(corridor.hops == 0)} == path_regions
        assert corridor.hops.max(initial=0) <= hops
        # Every corridor region of a path segment holds that segment's two ends.
        for s, region in enumerate(result.region_path_regions):
            if region < 0:
                continue
            A, b = corridor.regions[local[int(region)]]
            for point in (result.region_path[s], result.region_path[s + 1]):
                assert (A @ point <= b + 1e-7).all()
        inside, regions = result.region_path, result.region_path_regions
        np.testing.assert_array_equal(corridor.start_m, inside[0 if regions[0] >= 0 else 1])
        np.testing.assert_array_equal(corridor.goal_m, inside[-1 if regions[-1] >= 0 else -2])
        for ends, point in ((corridor.start_regions, corridor.start_m),
                            (corridor.goal_regions, corridor.goal_m)):
            assert ends
            for k in ends:
                A, b = corridor.regions[k]
                assert (A @ point <= b + 1e-7).all()
    assert checked >= 8


def drake_loader_rules(text):
    """What Drake's IrisRegions YAML loader needs: a map of name -> {ambient_dimension, A, b},
    no other fields, A's rows of `ambient_dimension` finite numbers, as many as b's."""
    regions = yaml.safe_load(text)
    assert isinstance(regions, dict)
    for name, region in regions.items():
        assert isinstance(name, str)
        assert set(region) == {"ambient_dimension", "A", "b"}, name
        dimension = region["ambient_dimension"]
        assert dimension in (2, 3)
        assert len(region["A"]) == len(region["b"]) > 0
        for row in region["A"]:
            assert len(row) == dimension
            assert all(isinstance(v, float) and math.isfinite(v) for v in row)
        assert all(isinstance(v, float) and math.isfinite(v) for v in region["b"])
    return regions


@pytest.mark.parametrize("hops", [0, 1])
def test_corridor_export_is_the_modules_corridor(forest, forest_vrm, tmp_path, hops):
    out = tmp_path / "corridor.yaml"
    run_cli("export", forest_vrm, "-f", "drake", "-o", out, "--corridor", "--from", *FROM,
            "--to", *TO, "--hops", hops)
    regions = drake_loader_rules(out.read_text())
    corridor = forest.corridor(forest.plan(FROM, TO), hops=hops)
    assert [int(name.split("_")[1]) for name in regions] == corridor.region_ids.tolist()
    for (A, b), name in zip(corridor.regions, regions):
        np.testing.assert_array_equal(A, regions[name]["A"])
        np.testing.assert_array_equal(b, regions[name]["b"])
    edges = json.loads((tmp_path / "corridor.edges.json").read_text())
    assert edges["region_count"] == len(corridor)
    assert edges["roadmap_region_count"] == len(forest)
    assert [(e["from_index"], e["to_index"]) for e in edges["edges"]] == corridor.edges
    forest.export_drake(str(tmp_path / "py.yaml"), edges_path=str(tmp_path / "py.edges.json"),
                        regions=corridor.region_ids.tolist())
    assert (tmp_path / "py.yaml").read_text() == out.read_text()
    assert (tmp_path / "py.edges.json").read_text() == (tmp_path / "corridor.edges.json").read_text()


def test_a_2d_roadmap_plans_in_the_plane(tmp_path):
    roadmap = voxroad.build_roadmap(voxroad.read_map(str(TB3), planar=True))
    free = np.argwhere(voxroad.read_map(str(TB3), planar=True).to_numpy() == 0)
    corner = np.array(roadmap.corner_m[:2])
    a = corner + (free[0] + 0.5) * roadmap.resolution_m
    b = corner + (free[-1] + 0.5) * roadmap.resolution_m
    result = roadmap.plan(a, b)
    assert result.solved and result.path.shape[1] == 2
    np.testing.assert_allclose(result.path[0], a)
    roadmap.export_drake(str(tmp_path / "plan.yaml"))
    regions = drake_loader_rules((tmp_path / "plan.yaml").read_text())
    assert {r["ambient_dimension"] for r in regions.values()} == {2}


def test_files_and_their_errors(forest, forest_vrm, tmp_path):
    with pytest.raises(FileNotFoundError) as missing:
        voxroad.load_roadmap(str(tmp_path / "none.vrm"))
    assert cli_error("info", tmp_path / "none.vrm") in str(missing.value)
    truncated = tmp_path / "truncated.vrm"
    truncated.write_bytes(forest_vrm.read_bytes()[:100])
    with pytest.raises(ValueError) as corrupt:
        voxroad.load_roadmap(str(truncated))
    assert str(corrupt.value) == cli_error("info", truncated)
    with pytest.raises(OSError):
        forest.save(str(tmp_path / "no_such_dir" / "x.vrm"))
    lean = voxroad.load_roadmap(str(forest_vrm))
    assert not lean.has_grids
    with pytest.raises(ValueError, match="loaded without its grids"):
        lean.save(str(tmp_path / "lean.vrm"))
    full = voxroad.load_roadmap(str(forest_vrm), grids=True)
    assert full.has_grids
    full.save(str(tmp_path / "again.vrm"))
    assert (tmp_path / "again.vrm").read_bytes() == forest_vrm.read_bytes()
    with pytest.raises(IndexError):
        forest.region(len(forest))
