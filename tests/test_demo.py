"""The bundled demo: its data, its configuration and its command."""

from importlib import resources

import pytest

from landlab_granularflow import cli
from landlab_granularflow.demo import demo_dem_text
from landlab_granularflow.demo import demo_release_text
from landlab_granularflow.demo import run_demo


@pytest.mark.parametrize(
    "name, generator", [("demo_slope.asc", demo_dem_text), ("demo_release.asc", demo_release_text)]
)
def test_shipped_data_is_the_generated_data(name, generator):
    shipped = resources.files("landlab_granularflow").joinpath(f"data/{name}").read_text()
    assert shipped == generator()


def test_demo_conserves_volume_and_runs_out(capsys):
    summary = run_demo(duration=40.0)
    assert summary["released"] == pytest.approx(summary["deposited"] + summary["outflow"])
    assert summary["volume_error"] < 1e-12
    assert 150.0 < summary["runout_length"] < 330.0
    assert 10.0 < summary["max_speed"] < 60.0
    # Coulomb friction tan 22 deg: the reach angle of the deposit toe is
    # close to, and not below, the friction angle (the energy line).
    assert 20.0 < summary["reach_angle"] < 30.0
    assert "runout length" in capsys.readouterr().out


def test_cli_demo_writes_netcdf_and_maps(tmp_path, capsys):
    assert cli.main(["demo", "--duration", "4", "--output", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "maximum speed" in out and "wrote" in out
    assert (tmp_path / "demo.nc").is_file()
    assert sorted(p.name for p in tmp_path.glob("*.png"))
