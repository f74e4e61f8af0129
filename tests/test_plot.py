"""Figures of a run: labels, transparency of dry cells, front positions, PNG output."""

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest

from landlab_granularflow.io.netcdf import dataset_to_grid
from landlab_granularflow.plot import front_position
from landlab_granularflow.plot import plot_comparison
from landlab_granularflow.plot import plot_front_position
from landlab_granularflow.plot import plot_hazard_map
from tests.io.test_netcdf import slope_run

matplotlib.use("Agg")

MAX_DEPTH_LABEL = "Peak bed-normal granular flow depth since the start of the run (m)"


@pytest.fixture(scope="module")
def runs():
    """The Savage-Hutter slope run (2 s, frames every 0.5 s) and a copy 1.5 times deeper."""
    flow, recorder = slope_run(duration=2.0, interval=0.5)
    ds = recorder.to_dataset()
    deeper = ds.copy()
    deeper["max_depth"] = ds["max_depth"] * 1.5
    return flow, ds, deeper


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def colorbar_label(fig):
    """The label of the last colour bar of a figure, on one line."""
    return fig.axes[-1].get_ylabel().replace("\n", " ")


def test_hazard_map_of_a_dataset_is_labelled_and_saved(runs, tmp_path):
    _, ds, _ = runs
    fig, ax = plot_hazard_map(ds, "max_depth")
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)"
    assert colorbar_label(fig) == MAX_DEPTH_LABEL
    path = tmp_path / "max_depth.png"
    fig.savefig(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_dry_cells_are_transparent(runs):
    _, ds, _ = runs
    fig, ax = plot_hazard_map(ds, "max_speed")
    shade, image = ax.get_images()
    dry = ds["max_depth"].values <= ds.attrs["parameter_arrival_depth"]
    assert dry.any() and (~dry).any()
    assert np.array_equal(np.ma.getmaskarray(image.get_array()), dry)
    assert np.array_equal(dry, np.isnan(ds["arrival_time"].values))
    assert image.get_cmap().get_bad()[3] == 0.0
    assert shade.get_array().shape == dry.shape


def test_threshold_zero_shows_the_film_around_the_flow(runs):
    _, ds, _ = runs
    image = plot_hazard_map(ds, "max_depth", threshold=0.0)[1].get_images()[1]
    dry = ds["max_depth"].values <= 0.0
    assert np.array_equal(np.ma.getmaskarray(image.get_array()), dry)
    assert dry.sum() < np.isnan(ds["arrival_time"].values).sum()


def test_arrival_time_map_masks_where_never_reached(runs):
    _, ds, _ = runs
    fig, ax = plot_hazard_map(ds, "arrival_time", cmap="plasma")
    data = ax.get_images()[1].get_array()
    assert np.array_equal(np.ma.getmaskarray(data), np.isnan(ds["arrival_time"].values))
    assert colorbar_label(fig).endswith("(s)")


def test_hazard_map_of_a_grid_matches_the_dataset(runs):
    flow, ds, _ = runs
    from_grid = plot_hazard_map(flow.grid, "granular_flow__max_pressure")[1].get_images()[1]
    from_file = plot_hazard_map(dataset_to_grid(ds), "max_pressure")[1].get_images()[1]
    assert np.array_equal(from_grid.get_array(), from_file.get_array())
    assert colorbar_label(from_grid.figure).endswith("(Pa)")


def test_hazard_map_of_a_frame_draws_on_given_axes(runs):
    _, ds, _ = runs
    fig, ax = plt.subplots()
    assert plot_hazard_map(ds, "depth", ax=ax, time=0.5, threshold=0.0) == (fig, ax)
    shown = ax.get_images()[1].get_array()
    depth = ds["depth"].sel(time=0.5).values
    assert np.array_equal(shown.filled(0.0), np.where(depth > 0.0, depth, 0.0))


def test_hazard_map_rejects_unknown_variables(runs):
    _, ds, _ = runs
    with pytest.raises(ValueError, match="no variable 'peak'"):
        plot_hazard_map(ds, "peak")
    with pytest.raises(ValueError, match="no field for 'peak'"):
        plot_hazard_map(runs[0].grid, "peak")
    with pytest.raises(ValueError, match="xarray.Dataset or a RasterModelGrid"):
        plot_hazard_map(np.zeros((3, 3)))


def test_front_moves_downslope(runs):
    _, ds, _ = runs
    front = front_position(ds, threshold=0.01)
    assert front.dims == ("time",) and front.attrs["units"] == "m"
    assert np.all(np.diff(front.values) >= 0.0) and front.values[-1] > front.values[0]
    downslope = front_position(ds, threshold=0.01, direction="downslope")
    assert np.allclose(downslope.values, front.values - float(ds["x"][0]))
    back = front_position(ds, threshold=0.01, direction="-x")
    assert np.all(back.values <= front.values)


def test_front_position_plot_is_labelled_and_saved(runs, tmp_path):
    _, ds, _ = runs
    fig, ax = plot_front_position(ds, threshold=0.05, label="run A")
    assert ax.get_xlabel() == "time (s)"
    assert ax.get_ylabel() == "Front position along x (m)"
    assert ax.get_legend().get_texts()[0].get_text() == "run A"
    (line,) = ax.get_lines()
    assert np.array_equal(line.get_xdata(), ds["time"].values)
    fig.savefig(tmp_path / "front.png")
    assert (tmp_path / "front.png").stat().st_size > 0


def test_front_position_rejects_a_bad_direction(runs):
    with pytest.raises(ValueError, match="direction must be one of"):
        front_position(runs[1], direction="up")


def test_comparison_shares_the_colour_scale(runs, tmp_path):
    _, ds_a, ds_b = runs
    fig, axes = plot_comparison(ds_a, ds_b, "max_depth", labels=("base", "deeper"))
    images = [ax.get_images()[1] for ax in axes]
    assert images[0].norm.vmin == images[1].norm.vmin
    assert images[0].norm.vmax == images[1].norm.vmax == float(ds_b["max_depth"].max())
    assert [ax.get_title() for ax in axes] == ["base", "deeper", "deeper - base"]
    difference = images[2].get_array()
    assert np.allclose(difference.compressed(), 0.5 * ds_a["max_depth"].values[~difference.mask])
    labels = [ax.get_ylabel().replace("\n", " ") for ax in fig.axes[3:]]
    assert labels == [
        MAX_DEPTH_LABEL,
        f"Difference in {MAX_DEPTH_LABEL[0].lower()}{MAX_DEPTH_LABEL[1:]}",
    ]
    fig.savefig(tmp_path / "comparison.png")
    assert (tmp_path / "comparison.png").stat().st_size > 0


def test_comparison_needs_the_same_grid(runs):
    _, ds_a, ds_b = runs
    with pytest.raises(ValueError, match="same grid"):
        plot_comparison(ds_a, ds_b.isel(x=slice(1, None)))
