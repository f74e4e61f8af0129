"""``granularflow run``: configurations, progress, summary, and clear errors."""

import numpy as np
import pytest
import xarray as xr

from landlab_granularflow import cli
from landlab_granularflow.demo import DEMO_CONFIG

CONFIG = """
[dem]
path = "{dem}"

[release]
polygon = [[40.0, 45.0], [60.0, 45.0], [60.0, 75.0], [40.0, 75.0]]
thickness = 1.5
thickness_is = "vertical"

[model]
rheology = {{name = "savage_hutter", switch = "componentwise"}}
basal_friction_angle = 22.0

[run]
duration = 6.0
output_interval = 2.0

[output]
netcdf = "slide.nc"
maps = false
"""


@pytest.fixture
def config(tmp_path):
    dem = DEMO_CONFIG.parent / "demo_slope.asc"
    path = tmp_path / "slide.toml"
    path.write_text(CONFIG.format(dem=dem))
    return path


def test_run_writes_the_recorded_run(config, tmp_path, capsys):
    assert cli.main(["run", str(config)]) == 0
    captured = capsys.readouterr()
    assert "released" in captured.out and "runout length" in captured.out
    assert "100.0 %" in captured.err  # the progress bar reached the end
    with xr.open_dataset(tmp_path / "slide-output" / "slide.nc") as ds:
        np.testing.assert_allclose(ds["time"].values, [0.0, 2.0, 4.0, 6.0])
        assert ds.attrs["parameter_rheology"] == "savage_hutter"
        assert float(ds["max_depth"].max()) > 0.5


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda text: text.replace("[run]", "[runs]"), "unknown table [runs]"),
        (lambda text: text.replace("duration = 6.0", "duration = -6.0"), "must be positive"),
        (lambda text: text.replace("thickness = 1.5\n", ""), "needs a thickness"),
        (lambda text: text.replace("basal_friction_angle", "friction"),
         "[model] friction: unknown keyword"),
        (lambda text: text.replace('"savage_hutter"', '"sticky"'), "needs a name, one of"),
        (lambda text: text.replace("demo_slope.asc", "missing.asc"), "missing.asc"),
        (lambda text: text.replace("[[40.0, 45.0], [60.0", "[[4040.0, 45.0], [4060.0").replace(
            "[60.0, 75.0], [40.0", "[4060.0, 75.0], [4040.0"), "contains no core node"),
        (lambda text: text + "\n[model.extra", "not valid TOML"),
    ],
)
def test_bad_input_exits_with_a_clear_message(config, capsys, edit, message):
    config.write_text(edit(config.read_text()))
    assert cli.main(["run", str(config), "--quiet"]) == cli.BAD_INPUT
    err = capsys.readouterr().err
    assert err.startswith("granularflow: error:") and message in err, err


def test_missing_config_file(tmp_path, capsys):
    assert cli.main(["run", str(tmp_path / "none.toml")]) == cli.BAD_INPUT
    assert "cannot read the configuration" in capsys.readouterr().err


def test_ensemble_command(tmp_path, capsys):
    folder = DEMO_CONFIG.parent
    text = (
        DEMO_CONFIG.read_text()
        .replace('"demo_slope.asc"', f'"{folder / "demo_slope.asc"}"')
        .replace('"demo_release.asc"', f'"{folder / "demo_release.asc"}"')
        .replace("duration = 60.0", "duration = 4.0")
    )
    config = tmp_path / "ensemble.toml"
    config.write_text(
        text + "\n[ensemble]\nmembers = 2\nseed = 3\nmaps = false\n"
        "[ensemble.parameters]\n"
        'basal_friction_angle = {distribution = "uniform", low = 20.0, high = 24.0}\n'
    )
    assert cli.main(["ensemble", str(config), "--workers", "0", "--quiet"]) == 0
    with xr.open_dataset(tmp_path / "ensemble-ensemble" / "ensemble.nc") as ds:
        assert ds.sizes["member"] == 2
        assert np.all((ds["basal_friction_angle"] >= 20.0) & (ds["basal_friction_angle"] <= 24.0))
