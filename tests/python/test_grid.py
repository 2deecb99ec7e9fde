"""Maps: the numpy round trip (copies and views), read_map as the tool reads, and errors."""
import numpy as np
import pytest

import voxroad
from conftest import MAPS_DIR, TB3, cli_error


def random_cells(shape, seed=0, fill=0.3):
    return np.random.default_rng(seed).random(shape) < fill


@pytest.mark.parametrize("dtype", [bool, np.uint8, np.int32, np.int64, np.uint16])
@pytest.mark.parametrize("order", ["C", "F"])
def test_numpy_round_trip(dtype, order):
    cells = np.asarray(random_cells((7, 5, 4)), dtype=dtype, order=order)
    grid = voxroad.OccupancyGrid.from_numpy(cells, 0.25, (1.0, -2.0, 0.5))
    assert grid.shape == (7, 5, 4)
    assert grid.resolution_m == 0.25
    assert grid.corner_m == (1.0, -2.0, 0.5)
    assert not grid.is_planar
    out = grid.to_numpy()
    assert out.dtype == np.uint8 and out.shape == (7, 5, 4)
    np.testing.assert_array_equal(out, cells.astype(np.uint8))
    assert grid.free_voxels == int((cells == 0).sum())


def test_slices_and_2d_maps():
    cells = random_cells((20, 18, 6), seed=3)
    view = cells[::2, 3:15, 1:5]  # neither C nor Fortran contiguous
    grid = voxroad.OccupancyGrid.from_numpy(view, 0.1)
    np.testing.assert_array_equal(grid.to_numpy(), view)
    plan = voxroad.OccupancyGrid.from_numpy(cells[:, :, 0], 0.05)
    assert plan.is_planar and plan.shape == (20, 18, 1)
    np.testing.assert_array_equal(plan.to_numpy(), cells[:, :, 0])


def test_to_numpy_is_a_read_only_view_that_keeps_the_map():
    import gc
    import weakref

    grid = voxroad.OccupancyGrid.from_numpy(random_cells((60, 50, 40)), 0.1)
    a, b = grid.to_numpy(), grid.to_numpy()
    assert np.shares_memory(a, b)
    assert a.base is grid
    assert a.flags.f_contiguous and not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1
    expected = np.array(a)
    alive = weakref.ref(grid) if hasattr(grid, "__weakref__") else None
    del grid, b
    gc.collect()
    np.testing.assert_array_equal(a, expected)
    if alive is not None:
        assert alive() is not None  # the view holds the map
        base = a.base
        del a, base
        gc.collect()
        assert alive() is None  # and lets it go with the view


@pytest.mark.parametrize(
    "array, resolution, message",
    [
        (np.full((3, 3, 3), 2), 0.1, "from_numpy: cells must be 0 (free) or 1 (occupied), got 2"),
        (np.zeros((3, 3, 3)), 0.1, "expected a bool or integer array (0 free, 1 occupied), got "
                                   "dtype float64"),
        (np.zeros((3, 3, 3, 2), dtype=bool), 0.1, "expected an array of shape (nx, ny, nz)"),
        (np.zeros((3, 0, 3), dtype=bool), 0.1, "dimension 1 has 0 cells"),
        (np.zeros((3, 3, 3), dtype=bool), -1.0, "resolution"),
    ],
)
def test_from_numpy_errors(array, resolution, message):
    with pytest.raises(ValueError, match=None) as error:
        voxroad.OccupancyGrid.from_numpy(array, resolution)
    assert message in str(error.value)


def test_a_bad_value_is_located():
    cells = np.zeros((4, 5, 6), dtype=np.uint8)
    cells[2, 3, 4] = 255
    with pytest.raises(ValueError, match=r"got 255 at \(2, 3, 4\)"):
        voxroad.OccupancyGrid.from_numpy(cells, 0.1)


def test_read_map_reads_as_the_tool_reads(tmp_path):
    grid = voxroad.read_map(str(TB3))
    assert grid.source == str(TB3)
    assert not grid.is_planar and grid.shape[2] > 1
    flat = voxroad.read_map(str(TB3), planar=True)
    assert flat.is_planar and flat.shape[:2] == grid.shape[:2]
    # The floor plan's walls are the extruded map's middle layer.
    np.testing.assert_array_equal(flat.to_numpy(), grid.to_numpy()[:, :, grid.shape[2] // 2])


def test_read_map_errors_carry_the_tools_messages(tmp_path):
    with pytest.raises(FileNotFoundError) as missing:
        voxroad.read_map("missing.nrrd")
    assert cli_error("build", "missing.nrrd", "-o", tmp_path / "x.vrm", "-q") in str(missing.value)
    assert missing.value.filename == "missing.nrrd"
    with pytest.raises(ValueError, match="unknown"):
        voxroad.read_map(str(TB3), unknown="maybe")
    with pytest.raises(ValueError, match="format: unknown format 'tiff'"):
        voxroad.read_map(str(TB3), format="tiff")
    with pytest.raises(ValueError):
        voxroad.read_map(str(MAPS_DIR / "tb3_sandbox.pgm"))  # a bare image needs a resolution


def test_forest_map_is_the_tools_default_map():
    a, b = voxroad.forest_map(), voxroad.forest_map(seed=1)
    assert a.shape == (167, 40, 40) and a.resolution_m == 0.3
    assert a.source == "forest_seed_0"
    assert (a.to_numpy() != b.to_numpy()).any()
