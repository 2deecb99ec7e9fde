"""The walk-through of docs/python.md runs as written: its python blocks in order, in one
namespace, from a folder whose maps/ is the project's. The Drake block (marked '# pydrake') runs
against stand-ins of the Drake classes it calls, which check what Drake would: HPolyhedron
shapes, the edges' indices and the dimension."""
import os
import re
import sys
import types

import numpy as np

from conftest import MAPS_DIR, PROJECT_DIR

DOC = PROJECT_DIR / "docs" / "python.md"


def python_blocks():
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


class FakeHPolyhedron:
    def __init__(self, A, b):
        A, b = np.asarray(A), np.asarray(b)
        assert A.ndim == 2 and b.shape == (A.shape[0],) and A.shape[0] > 0
        assert np.isfinite(A).all() and np.isfinite(b).all()
        self.dimension = A.shape[1]


class FakePoint:
    def __init__(self, x):
        self.dimension = len(np.asarray(x))


class FakeGcs:
    def __init__(self, dimension):
        self.dimension = dimension
        self.calls = []

    def AddRegions(self, regions, edges_between_regions=None, order=0):
        assert all(r.dimension == self.dimension for r in regions)
        for u, v in edges_between_regions or []:
            assert isinstance(u, int) and isinstance(v, int)
            assert 0 <= u < len(regions) and 0 <= v < len(regions) and u != v
        self.calls.append(("AddRegions", len(regions), order))
        return types.SimpleNamespace(size=len(regions))

    def AddEdges(self, a, b, edges_between_regions):
        assert edges_between_regions
        for u, v in edges_between_regions:
            assert 0 <= u < a.size and 0 <= v < b.size
        self.calls.append(("AddEdges",))

    def AddPathLengthCost(self):
        self.calls.append(("AddPathLengthCost",))

    def SolvePath(self, source, target):
        return None, None


def fake_pydrake(monkeypatch):
    optimization = types.ModuleType("pydrake.geometry.optimization")
    optimization.HPolyhedron, optimization.Point = FakeHPolyhedron, FakePoint
    planning = types.ModuleType("pydrake.planning")
    planning.GcsTrajectoryOptimization = FakeGcs
    for name, module in [("pydrake", types.ModuleType("pydrake")),
                         ("pydrake.geometry", types.ModuleType("pydrake.geometry")),
                         ("pydrake.geometry.optimization", optimization),
                         ("pydrake.planning", planning)]:
        monkeypatch.setitem(sys.modules, name, module)


def test_walkthrough_runs(tmp_path, monkeypatch, capsys):
    os.symlink(MAPS_DIR, tmp_path / "maps")
    monkeypatch.chdir(tmp_path)
    blocks = python_blocks()
    assert len(blocks) >= 6
    namespace = {}
    drake_blocks = 0
    for block in blocks:
        if block.startswith("# pydrake"):
            fake_pydrake(monkeypatch)
            drake_blocks += 1
        exec(compile(block, str(DOC), "exec"), namespace)
    assert drake_blocks == 1
    gcs = namespace["gcs"]
    assert [c[0] for c in gcs.calls] == ["AddRegions", "AddRegions", "AddRegions", "AddEdges",
                                        "AddEdges", "AddPathLengthCost"]
    printed = capsys.readouterr().out
    assert "<voxroad.OccupancyGrid 384 x 384 x 1 of 0.05 m (2D) from maps/tb3_sandbox.yaml>" in printed
    assert "solved" in printed and "path over the wall: True" in printed
    assert (tmp_path / "tb3.vrm").exists()
