"""The bundled demo: its data, its command line and its figures."""

from importlib import resources

import pytest

from landlab_granularflow import cli
from landlab_granularflow.demo import demo_dem_text
from landlab_granularflow.demo import run_demo


def test_shipped_dem_is_the_generated_one():
    shipped = resources.files("landlab_granularflow").joinpath("data/demo_slope.asc").read_text()
    assert shipped == demo_dem_text()


def test_demo_conserves_volume_and_runs_out(capsys):
    summary = run_demo(duration=40.0)
    assert summary["volume_error"] < 1e-12
    assert 150.0 < summary["runout_length"] < 330.0
    assert 10.0 < summary["max_speed"] < 60.0
    assert "runout length" in capsys.readouterr().out


def test_cli_demo(capsys):
    assert cli.main(["demo", "--duration", "5"]) == 0
    assert "maximum speed" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["demo", "--duration", "-1"])
    assert exit_info.value.code == 2
