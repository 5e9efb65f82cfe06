"""Grid: numpy round trips, the row order, map_server files and bad input."""

import math

import numpy as np
import pytest

import nlocsm


def ramp_cells(height=5, width=7):
    """Every cell different, so a flip or transpose cannot go unnoticed."""
    return (np.arange(height * width, dtype=np.uint8) * 7).reshape(height, width)


def test_cells_round_trip_exactly():
    cells = ramp_cells()
    grid = nlocsm.Grid(cells, 0.05, (1.0, -2.0))
    assert grid.shape == (5, 7) and grid.width == 7 and grid.height == 5
    assert grid.resolution == 0.05 and grid.origin == (1.0, -2.0)
    out = grid.cells()
    assert out.dtype == np.uint8 and out.shape == (5, 7)
    np.testing.assert_array_equal(out, cells)


def test_probabilities_round_trip_through_the_8_bit_cells():
    cells = ramp_cells()
    p = nlocsm.Grid(cells, 0.1).probabilities()
    assert p.dtype == np.float32
    np.testing.assert_array_equal(p, cells.astype(np.float32) / np.float32(255))
    # The quantised probabilities map back to the same cells, float32 or float64.
    np.testing.assert_array_equal(nlocsm.Grid(p, 0.1).cells(), cells)
    np.testing.assert_array_equal(nlocsm.Grid(p.astype(np.float64), 0.1).cells(), cells)


def test_probabilities_quantise_as_the_cpp_class():
    p = np.array([[0.0, 0.5, 1.0, 0.1, 0.9, 1 / 510]])
    assert nlocsm.Grid(p, 1.0).cells().tolist() == [[0, 128, 255, 26, 230, 1]]


def test_row_zero_is_the_bottom_of_the_map():
    # Only cell (i=2, j=0) is occupied: the bottom row, third column.
    data = np.zeros((4, 5))
    data[0, 2] = 1.0
    grid = nlocsm.Grid(data, 0.5, (10.0, 20.0))
    assert grid.probability(2, 0) == 1.0
    assert grid.probability(2, 3) == 0.0
    # Its centre is half a cell above the origin's y, 2.5 cells right of its x.
    assert grid.cell_center(2, 0) == (10.0 + 2.5 * 0.5, 20.0 + 0.5 * 0.5)
    assert grid.world_to_cell(11.3, 20.1) == (2, 0)
    assert grid.world_to_cell(11.3, 21.9) == (2, 3)
    assert grid.world_to_cell(9.9, 20.1) is None
    assert grid.world_to_cell(math.nan, 20.1) is None
    assert grid.probability(-1, 0) == 0.0  # outside reads 0


def test_non_contiguous_and_fortran_arrays_read_by_index():
    cells = ramp_cells(6, 8)
    for view in (cells[::2, ::3], np.asfortranarray(cells), cells.T.copy().T, cells[:, 1:]):
        np.testing.assert_array_equal(nlocsm.Grid(view, 0.05).cells(), view)
    p = cells.astype(np.float64) / 255
    np.testing.assert_array_equal(nlocsm.Grid(p[1::2, ::-1], 0.05).cells(), cells[1::2, ::-1])
    big_endian = (cells.astype(">f8") / 255)
    np.testing.assert_array_equal(nlocsm.Grid(big_endian, 0.05).cells(), cells)


def test_filled():
    grid = nlocsm.Grid.filled(3, 2, 0.25, (0.5, 0.5), fill=0.5)
    assert grid.shape == (2, 3)
    assert (grid.cells() == 128).all()


def test_load_map_flips_the_pgm_rows(tmp_path):
    # A hand-written map_server map: image row 0 is the top of the map.
    image = ramp_cells(4, 6)
    (tmp_path / "m.pgm").write_bytes(b"P5\n6 4\n255\n" + image.tobytes())
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    grid = nlocsm.load_map(tmp_path / "m.yaml")
    assert grid.shape == (4, 6) and grid.resolution == 0.1 and grid.origin == (-1.0, 2.0)
    # p = (255 - v) / 255, and grid row j is image row height - 1 - j.
    np.testing.assert_array_equal(grid.cells(), np.flipud(255 - image))
    assert nlocsm.load_map(str(tmp_path / "m.yaml")).cells().tolist() == grid.cells().tolist()


def test_save_map_then_load_map_gives_the_same_cells(tmp_path):
    grid = nlocsm.Grid(ramp_cells(5, 3), 0.05, (0.25, -4.5))
    nlocsm.save_map(grid, tmp_path / "out.yaml")
    back = nlocsm.load_map(tmp_path / "out.yaml")
    np.testing.assert_array_equal(back.cells(), grid.cells())
    assert back.origin == grid.origin and back.resolution == grid.resolution
    # The PGM on disk is top row first, 255 - cell.
    pgm = (tmp_path / "out.pgm").read_bytes()
    pixels = np.frombuffer(pgm[-15:], dtype=np.uint8).reshape(5, 3)
    np.testing.assert_array_equal(pixels, np.flipud(255 - grid.cells()))


@pytest.mark.parametrize("data, error, message", [
    (np.zeros((3, 4), dtype=np.int64), TypeError, "float32/float64 probabilities"),
    (np.zeros((3, 4), dtype=bool), TypeError, "or uint8 cells"),
    (np.zeros((3, 4), dtype=np.float16), TypeError, "got dtype float16"),
    ([["a", "b"]], TypeError, "got dtype <U1"),
    (np.zeros(5), ValueError, "must be 2-D"),
    (np.zeros((2, 3, 4)), ValueError, "got shape (2, 3, 4)"),
    (np.zeros((0, 4)), ValueError, "the map is empty"),
    (np.zeros((4, 0), dtype=np.uint8), ValueError, "the map is empty"),
    (np.array([[0.5, np.nan]]), ValueError, "got nan at data[0, 1]"),
    (np.array([[0.5], [1.5]]), ValueError, "must be in [0, 1], got 1.5 at data[1, 0]"),
    (np.array([[-0.25]]), ValueError, "got -0.25"),
    (np.array([[np.inf]]), ValueError, "got inf"),
])
def test_bad_arrays_raise(data, error, message):
    with pytest.raises(error) as info:
        nlocsm.Grid(data, 0.05)
    assert message in str(info.value)


@pytest.mark.parametrize("resolution", [0.0, -0.05, math.nan, math.inf])
def test_bad_resolution_raises(resolution):
    with pytest.raises(ValueError, match="resolution must be a positive number"):
        nlocsm.Grid(np.zeros((2, 2)), resolution)


def test_bad_origin_raises():
    with pytest.raises(ValueError, match="origin must be finite"):
        nlocsm.Grid(np.zeros((2, 2)), 0.05, (math.nan, 0.0))
    with pytest.raises(ValueError, match=r"origin must be \(x, y\).*got 3 items"):
        nlocsm.Grid(np.zeros((2, 2)), 0.05, (0.0, 0.0, 0.0))
    with pytest.raises(TypeError, match=r"origin must be \(x, y\).*got str"):
        nlocsm.Grid(np.zeros((2, 2)), 0.05, "00")


def test_bad_filled_raises():
    with pytest.raises(ValueError, match="grid size must be positive"):
        nlocsm.Grid.filled(0, 3, 0.05)
    with pytest.raises(ValueError, match="fill must be a probability"):
        nlocsm.Grid.filled(2, 3, 0.05, fill=2.0)


def test_load_map_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="map file not found"):
        nlocsm.load_map(tmp_path / "missing.yaml")
    (tmp_path / "bad.yaml").write_text("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n")
    with pytest.raises(ValueError, match="bad.yaml: resolution must be positive"):
        nlocsm.load_map(tmp_path / "bad.yaml")
    (tmp_path / "noimage.yaml").write_text("image: none.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(ValueError, match="none.pgm: cannot open"):
        nlocsm.load_map(tmp_path / "noimage.yaml")
    (tmp_path / "trunc.pgm").write_bytes(b"P5\n6 4\n255\n" + b"\0" * 5)
    (tmp_path / "trunc.yaml").write_text("image: trunc.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(ValueError, match="truncated pixel data"):
        nlocsm.load_map(tmp_path / "trunc.yaml")


def test_save_map_error(tmp_path):
    with pytest.raises(OSError, match="cannot write"):
        nlocsm.save_map(nlocsm.Grid.filled(2, 2, 0.05), tmp_path / "no" / "such" / "dir.yaml")


def test_a_matcher_refuses_an_empty_map_only_through_the_grid():
    # A Grid is never empty (the constructor refuses it), so ScanMatcher always has a map.
    with pytest.raises(ValueError, match="the map is empty"):
        nlocsm.ScanMatcher(nlocsm.Grid(np.zeros((0, 0)), 0.05))
