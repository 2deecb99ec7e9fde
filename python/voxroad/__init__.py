"""voxroad: roadmaps of convex free-space regions of 3D occupancy maps, and plans through them.

Read a map (``read_map``, ``OccupancyGrid.from_numpy``), build a roadmap (``build_roadmap``) or
load one (``load_roadmap``), then locate points, plan (``Roadmap.plan``) and take the corridor of
a path (``Roadmap.corridor``) for a graph-of-convex-sets solver. docs/python.md walks through it.
"""
from ._voxroad import (
    Corridor,
    OccupancyGrid,
    PlanResult,
    Roadmap,
    __version__,
    build_roadmap,
    forest_map,
    load_roadmap,
    read_map,
)

__all__ = [
    "Corridor",
    "OccupancyGrid",
    "PlanResult",
    "Roadmap",
    "__version__",
    "build_roadmap",
    "forest_map",
    "load_roadmap",
    "read_map",
]
