"""Type stubs of voxroad's compiled module (docs/python.md has the walk-through)."""
from typing import Callable, Optional, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

Polytope = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]
"""(A, b): the set {x : A x <= b}; A of shape (m, 3) with unit rows, b of shape (m,), metres."""

class OccupancyGrid:
    """A dense occupancy map; 0 free, 1 occupied; outside the map counts as occupied."""

    @staticmethod
    def from_numpy(
        array: npt.ArrayLike, resolution_m: float, corner_m: Sequence[float] = (0.0, 0.0, 0.0)
    ) -> OccupancyGrid:
        """A map from a bool or 0/1 integer array of shape (nx, ny, nz), or (nx, ny) for 2D."""
    def to_numpy(self) -> npt.NDArray[np.uint8]:
        """A read-only uint8 view (nx, ny, nz) or (nx, ny), x fastest; no copy."""
    @property
    def shape(self) -> tuple[int, int, int]: ...
    @property
    def resolution_m(self) -> float: ...
    @property
    def corner_m(self) -> tuple[float, float, float]: ...
    @property
    def is_planar(self) -> bool: ...
    @property
    def free_voxels(self) -> int: ...
    @property
    def source(self) -> str: ...

def read_map(
    path: str,
    *,
    format: Optional[str] = None,
    resolution_m: float = 0.0,
    unknown: str = "occupied",
    planar: bool = False,
    height_m: float = 2.5,
    floor: bool = True,
    ceiling: bool = True,
    crop_margin: int = -1,
    max_voxels: int = 500000000,
    crop_m: Optional[Sequence[float]] = None,
    fill: bool = False,
) -> OccupancyGrid:
    """Reads a map as `voxroad build MAP` does (OSError: unreadable file; ValueError: bad input)."""

def forest_map(seed: int = 0) -> OccupancyGrid:
    """The built-in forest map of `voxroad build` without a map."""

def build_roadmap(
    grid: OccupancyGrid,
    *,
    robot_radius_m: float = 0.0,
    robot_box_m: Optional[Sequence[float]] = None,
    robot_cylinder_m: Optional[Sequence[float]] = None,
    mode: str = "shape_aware",
    max_expansions: int = 60,
    centre_repair: bool = True,
    centre_repair_expansions: int = 8,
    centre_goal: float = 0.997,
    tile_voxels: int = 0,
    threads: int = 0,
    min_free_volume_m3: float = 0.0,
    min_free_area_m2: float = 0.0,
    progress: Optional[Callable[[str, float], None]] = None,
) -> Roadmap:
    """Builds a roadmap as `voxroad build` does, with its options and defaults; releases the GIL."""

def load_roadmap(path: str, *, grids: bool = False) -> Roadmap:
    """Reads a roadmap file (.vrm); grids=False keeps the convex grids compressed."""

class Roadmap:
    """Convex free-space regions of a map, their exact region graph and the map's occupancy."""

    def __len__(self) -> int: ...
    @property
    def region_count(self) -> int: ...
    @property
    def edge_count(self) -> int: ...
    @property
    def is_planar(self) -> bool: ...
    @property
    def dimension(self) -> int: ...
    @property
    def shape(self) -> tuple[int, int, int]: ...
    @property
    def resolution_m(self) -> float: ...
    @property
    def corner_m(self) -> tuple[float, float, float]: ...
    @property
    def source(self) -> str: ...
    @property
    def robot(self) -> dict[str, object]: ...
    @property
    def has_grids(self) -> bool: ...
    @property
    def build_stats(self) -> Optional[dict[str, object]]: ...
    @property
    def component_count(self) -> int: ...
    def occupancy(self) -> OccupancyGrid:
        """The inflated occupancy the regions were grown on (a copy)."""
    def region(self, i: int) -> Polytope: ...
    def regions(self) -> list[Polytope]: ...
    def chebyshev_centres(self) -> npt.NDArray[np.float64]: ...
    def chebyshev_radii(self) -> npt.NDArray[np.float64]: ...
    def edges(self) -> dict[str, npt.NDArray[np.generic]]:
        """Arrays i, j (int64, i < j), witness_m (m, 3), radius_m (m,), length_m (m,)."""
    def components(self) -> npt.NDArray[np.int64]: ...
    def locate(self, points: npt.ArrayLike, tol_m: float = 1e-09) -> npt.NDArray[np.int64]:
        """For each point of (N, 3) (or (N, 2) in 2D) the lowest region id holding it, or -1."""
    def locate_all(self, point: npt.ArrayLike, tol_m: float = 1e-09) -> list[int]: ...
    def reachable(self, point: npt.ArrayLike) -> dict[str, object]:
        """component, regions, free_voxels, free_volume_m3 (free_area_m2 on a 2D map)."""
    def save(self, path: str) -> None: ...
    def export_drake(
        self, path: str, *, edges_path: Optional[str] = None, regions: Optional[Sequence[int]] = None
    ) -> None: ...
    def plan(
        self,
        start: npt.ArrayLike,
        goal: npt.ArrayLike,
        *,
        time_limit_s: float = 1.0,
        alternatives: int = 0,
        heuristic_weight: float = 1.05,
        straighten: bool = True,
        height_band: Optional[tuple[float, float]] = None,
    ) -> PlanResult:
        """Shortest path through the regions, as `voxroad plan` finds it; releases the GIL."""
    def corridor(self, plan_result: PlanResult, hops: int = 1) -> Corridor:
        """The path's regions and their neighbours within `hops` edges, renumbered."""

class PlanResult:
    """The outcome of Roadmap.plan."""

    @property
    def status(self) -> str: ...
    @property
    def solved(self) -> bool: ...
    @property
    def path(self) -> npt.NDArray[np.float64]: ...
    @property
    def length_m(self) -> float: ...
    @property
    def regions(self) -> npt.NDArray[np.int64]: ...
    @property
    def region_path(self) -> npt.NDArray[np.float64]: ...
    @property
    def region_path_regions(self) -> npt.NDArray[np.int64]: ...
    @property
    def message(self) -> str: ...
    @property
    def total_ms(self) -> float: ...
    def __bool__(self) -> bool: ...

class Corridor:
    """A path's regions and their k-hop neighbours with the edges among them, renumbered."""

    @property
    def regions(self) -> list[Polytope]: ...
    @property
    def region_ids(self) -> npt.NDArray[np.int64]: ...
    @property
    def hops(self) -> npt.NDArray[np.int64]: ...
    @property
    def edges(self) -> list[tuple[int, int]]: ...
    @property
    def undirected_edges(self) -> npt.NDArray[np.int64]: ...
    @property
    def start_regions(self) -> list[int]: ...
    @property
    def goal_regions(self) -> list[int]: ...
    @property
    def start_m(self) -> npt.NDArray[np.float64]:
        """The point start_regions hold: the path's start, or its first segment's end."""
    @property
    def goal_m(self) -> npt.NDArray[np.float64]:
        """The point goal_regions hold: the path's goal, or its last segment's start."""
    def __len__(self) -> int: ...
