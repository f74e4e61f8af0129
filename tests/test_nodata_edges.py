"""DEM edges: material leaves through NoData cells unless they are walls.

A 30 degree slope bends into a flat valley floor inside a shallow trough; the
DEM is written as ESRI ASCII once whole and once clipped (NoData beyond
x = 120 m, a region that reaches the east edge of the file). The same release
runs on the three: the whole DEM, the clipped one with open NoData cells (the
default) and the clipped one with walls.
"""

import numpy as np
import pytest
from landlab import NodeStatus
from landlab import RasterModelGrid
from landlab.io import esri_ascii

from landlab_granularflow import runner
from landlab_granularflow.demo import slope_to_flat
from landlab_granularflow.io import read_dem
from landlab_granularflow.io import read_run
from landlab_granularflow.release import slope_cosine

DX = 5.0  # m
SHAPE = (11, 40)
CLIP_X = 120.0  # m: the clipped DEM has no data east of it, in the runout
NEAR_EDGE = (CLIP_X - 2.0 * DX, CLIP_X)  # the last three valid columns, m


def valley():
    """Grid of the whole DEM: slope to x = 100 m, flat beyond, a trough along the axis."""
    grid = RasterModelGrid(SHAPE, xy_spacing=DX)
    y_axis = 0.5 * DX * (SHAPE[0] - 1)
    z = slope_to_flat(grid.x_of_node, 30.0, 40.0, 100.0) + 0.01 * (grid.y_of_node - y_axis) ** 2
    grid.add_field("topographic__elevation", z, at="node")
    return grid


def write_case(folder, clipped, nodata=None):
    """A DEM file and a TOML run of a 2 m release on the slope; return the TOML path."""
    folder.mkdir()
    grid = valley()
    z = grid.at_node["topographic__elevation"]
    if clipped:
        z[grid.x_of_node > CLIP_X] = -9999.0
    (folder / "dem.asc").write_text(
        esri_ascii.dump(grid, name="topographic__elevation", nodata_value=-9999)
    )
    dem = f'path = "dem.asc"\n{"" if nodata is None else f"nodata = {nodata!r}"}'
    (folder / "run.toml").write_text(
        f"[dem]\n{dem}\n"
        "[release]\npolygon = [[12.5, 12.5], [37.5, 12.5], [37.5, 37.5], [12.5, 37.5]]\n"
        "thickness = 2.0\n"
        '[model]\nrheology = "savage_hutter"\nbasal_friction_angle = 17.0\n'
        "internal_friction_angle = 30.0\n"
        "[run]\nduration = 40.0\noutput_interval = 1.0\nstop_at_rest = true\n"
        "[output]\nmaps = false\n"
    )
    return folder / "run.toml"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Summary and final depth (m, at nodes) of the three runs, by name."""
    folder = tmp_path_factory.mktemp("edges")
    cases = {
        "whole": write_case(folder / "whole", clipped=False),
        "open": write_case(folder / "open", clipped=True),
        "wall": write_case(folder / "wall", clipped=True, nodata="wall"),
    }
    results = {}
    for name, config in cases.items():
        summary = runner.run(config, config.parent / "out")
        final = read_run(summary["files"][0])["final_depth"].values.ravel()
        results[name] = summary, final
    return results


def test_material_leaves_through_the_nodata_edge(runs):
    summary, _ = runs["open"]
    released = summary["released"]
    # 5 x 5 nodes of 25 m2, 2 m thick normal to the 30 degree slope.
    assert released == pytest.approx(25 * 25.0 * 2.0 / np.cos(np.radians(30.0)), rel=0.01)
    assert summary["outflow"] > 0.5 * released
    assert abs(summary["deposited"] + summary["outflow"] - released) <= 1e-12 * released
    by_edge = summary["outflow_by_edge"]
    assert sum(by_edge.values()) == pytest.approx(summary["outflow"], rel=1e-12)
    assert by_edge["nodata"] >= 0.99 * summary["outflow"]
    main = summary["outflow_exits"][0]
    # The first NoData column (a trace leaves at the grid's sides too).
    assert main["x"] == pytest.approx(CLIP_X + DX, abs=0.01 * DX)
    assert main["y"] == pytest.approx(25.0, abs=DX)  # the trough's axis
    lines = "\n".join(runner.format_summary(summary))
    assert "left the grid: " in lines and "at NoData cells" in lines
    inside = (SHAPE[0] - 2) * np.count_nonzero(valley().x_of_node[1 : SHAPE[1] - 1] > CLIP_X)
    assert summary["open_inside"] == inside
    assert f"{inside} open node(s) inside the grid's edges" in lines


def test_the_deposit_at_an_open_edge_is_no_thicker_than_where_the_dem_goes_on(runs):
    x = valley().x_of_node
    near = (x >= NEAR_EDGE[0]) & (x <= NEAR_EDGE[1])
    deposit = {name: final[near] for name, (_, final) in runs.items()}
    assert deposit["whole"].max() > 1.0  # the flow runs on beyond the clip
    # Nothing piles up at an open edge: node by node within 2 cm (1.7 cm
    # measured on a flank of the deposit), the peak no higher.
    assert np.all(deposit["open"] <= deposit["whole"] + 0.02)
    assert deposit["open"].max() <= deposit["whole"].max()
    # Walls keep today's behaviour: the material piles up against them.
    assert deposit["wall"].max() > 2.0 * deposit["whole"].max()


def test_walls_keep_the_material(runs, tmp_path):
    summary, _ = runs["wall"]
    nodata = valley().x_of_node > CLIP_X
    assert summary["closed_nodes"] == np.count_nonzero(nodata)
    assert summary["open_inside"] == 0
    # What piles up against the walls spreads to the grid's own perimeter,
    # which stays open: 0.6 % of the release leaves there (measured).
    assert summary["outflow_by_edge"]["nodata"] == summary["outflow_by_edge"]["east"] == 0.0
    assert summary["outflow"] <= 1e-2 * summary["released"]
    assert abs(summary["deposited"] + summary["outflow"] - summary["released"]) <= (
        1e-12 * summary["released"]
    )
    walled = read_dem(
        write_case(tmp_path / "walls", clipped=True).parent / "dem.asc", nodata="wall"
    )
    np.testing.assert_array_equal(walled.status_at_node == NodeStatus.CLOSED, nodata)


def test_open_nodata_continues_the_slope(tmp_path):
    """On a plane cut by NoData, the slopes at the valid cells are those of the whole plane."""
    grid = RasterModelGrid((8, 9), xy_spacing=DX)
    z = grid.add_field("topographic__elevation", 0.6 * grid.x_of_node - 0.3 * grid.y_of_node)
    whole = slope_cosine(grid)
    z[(grid.x_of_node > 22.0) | ((grid.y_of_node > 12.0) & (grid.x_of_node < 12.0))] = -9999.0
    (tmp_path / "plane.asc").write_text(
        esri_ascii.dump(grid, name="topographic__elevation", nodata_value=-9999)
    )
    clipped = read_dem(tmp_path / "plane.asc")
    core = clipped.status_at_node == NodeStatus.CORE
    np.testing.assert_allclose(slope_cosine(clipped)[core], whole[core], rtol=0, atol=1e-12)
