"""A run ends on the first stop criterion that holds, at the step it holds.

The criteria (:mod:`landlab_granularflow.stopping`): exact rest, the
kinetic energy or the momentum below a fraction of its peak, and the
duration. Each ends a run where it should: a block on a plane less steep
than its friction angle comes to rest; a Voellmy film draining off a slope
steeper than its friction angle never does, and ends on its kinetic energy
(com1DFA's criterion) or its momentum (MoT-Voellmy's). The totals the
criteria read are checked against sums over the fields, and against the
series and attributes of the run file; a resumed run keeps its peaks and
ends where an uninterrupted one does, bit for bit.
"""

import math

import numpy as np
import pytest
from landlab import RasterModelGrid
from landlab.io import esri_ascii

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow import cli
from landlab_granularflow import read_run
from landlab_granularflow import runner
from landlab_granularflow.driver import advance
from landlab_granularflow.driver import output_times
from landlab_granularflow.model_table import ConfigError
from landlab_granularflow.stopping import StopCriteria
from tests.test_resume import assert_same_run

DENSITY = 2000.0  # kg/m^3, the component's default
FILM_SLOPE = 20.0  # degrees, steeper than the film's friction angle
FILM_MU = 0.155  # Voellmy's mu, a friction angle of 8.8 degrees
FILM_XI = 1000.0  # m/s^2


def block_on_a_plane():
    """A 1 m block on a walled 10 degree plane, friction angle 20 degrees: it stops in ~2 s."""
    grid = RasterModelGrid((14, 14), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    slope = math.tan(math.radians(10.0))
    grid.add_field("topographic__elevation", -slope * grid.x_of_node, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    block = (np.abs(grid.x_of_node - 6.5) < 2.6) & (np.abs(grid.y_of_node - 6.5) < 2.6)
    depth[block] = 1.0
    return ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=20.0)


def film_grid():
    """A 20 degree slope open at its foot (east), a 0.5 m layer released near its top."""
    grid = RasterModelGrid((8, 60), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(False, True, True, True)
    slope = math.tan(math.radians(FILM_SLOPE))
    grid.add_field("topographic__elevation", -slope * grid.x_of_node, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    x = grid.x_of_node
    depth[(x >= 2.0) & (x <= 8.0) & (grid.status_at_node == grid.BC_NODE_IS_CORE)] = 0.5
    return grid


FILM_MODEL = {
    "rheology": "hydraulic",
    "basal_friction": "voellmy",
    "basal_friction_angle": math.degrees(math.atan(FILM_MU)),
    "voellmy_xi": FILM_XI,
}


def film_on_a_slope():
    return ShallowGranularFlow(film_grid(), **FILM_MODEL)


def totals_from_fields(flow):
    """``sum rho V |U|^2 / 2`` and ``sum rho V |U|`` from the fields, ``V`` a node's volume.

    ``U`` is the velocity along the bed: its horizontal components are the
    velocity fields, its vertical one follows the plane, ``w = u dz/dx``.
    """
    grid = flow.grid
    u = grid.at_node["granular_flow__x_velocity"]
    v = grid.at_node["granular_flow__y_velocity"]
    w = -math.tan(math.radians(FILM_SLOPE)) * u
    volume = flow.vertical_thickness * grid.dx * grid.dy
    speed = np.sqrt(u * u + v * v + w * w)
    return 0.5 * DENSITY * np.sum(volume * speed**2), DENSITY * np.sum(volume * speed)


def run_recording_each_step(flow, criteria, duration):
    """Run to ``duration`` or ``criteria``; (time, kinetic energy, momentum) after each step."""
    seen = []

    def ended():
        seen.append((flow.elapsed_time, flow.kinetic_energy, flow.momentum))
        return criteria.reason(flow) is not None

    flow.run_one_step(duration, until=ended)
    return seen


def test_a_block_below_its_friction_angle_ends_at_the_step_it_comes_to_rest():
    flow = block_on_a_plane()
    end = advance(flow, output_times(60.0, 1.0), stop=StopCriteria(kinetic_energy=None))
    assert StopCriteria().reason(flow) == "rest"
    assert end == flow.came_to_rest == flow.elapsed_time
    assert 1.5 < end < 3.0  # it spreads for two seconds, far short of the 60 s
    assert flow.kinetic_energy == flow.momentum == 0.0
    assert flow.moving_material() == (0.0, 0.0)
    assert flow.peak_kinetic_energy > 0.0


def test_the_totals_are_the_sums_over_the_fields():
    flow = film_on_a_slope()
    assert (flow.kinetic_energy, flow.momentum) == (0.0, 0.0)  # before the first step
    seen = []
    for _ in range(10):
        seen += run_recording_each_step(flow, StopCriteria(rest=False, kinetic_energy=None), 1.0)
        energy, momentum = totals_from_fields(flow)
        assert flow.kinetic_energy == pytest.approx(energy, rel=1e-12)
        assert flow.momentum == pytest.approx(momentum, rel=1e-12)
    # The peaks are the largest totals of all the internal steps.
    assert flow.peak_kinetic_energy == max(energy for _, energy, _ in seen)
    assert flow.peak_momentum == max(momentum for _, _, momentum in seen)
    # 10 s after the release most of the layer slides at several m/s.
    assert 1e5 < flow.kinetic_energy < 1e7 and 1e4 < flow.momentum < 1e6


@pytest.mark.parametrize("criterion, index", [("kinetic_energy", 1), ("momentum", 2)])
def test_a_draining_voellmy_film_ends_at_the_step_its_measure_falls_below_the_fraction(
    criterion, index
):
    flow = film_on_a_slope()
    criteria = StopCriteria(**{"rest": False, "kinetic_energy": None, criterion: 0.01})
    seen = np.array(run_recording_each_step(flow, criteria, 200.0))
    values = seen[:, index]
    running_peak = np.maximum.accumulate(values)
    assert values[-1] < 0.01 * running_peak[-1]  # met at the last step ...
    assert np.all(values[:-1] >= 0.01 * running_peak[:-1])  # ... and at no step before it
    assert criteria.reason(flow) == criterion and flow.elapsed_time == seen[-1, 0]
    peak = flow.peak_kinetic_energy if criterion == "kinetic_energy" else flow.peak_momentum
    assert peak == running_peak[-1]
    # A film on a slope steeper than its friction angle still moves: no rest.
    assert not flow.at_rest
    volume, speed = flow.moving_material()
    assert 0.0 < volume < 0.25 * 21.0 and 0.5 < speed < 5.0  # of 21 m^3 released


def test_the_energy_criterion_ends_a_film_before_the_momentum_one_and_rest_after_both():
    ends = {}
    for name, criteria in (
        ("kinetic_energy", StopCriteria(rest=False)),
        ("momentum", StopCriteria(rest=False, kinetic_energy=None, momentum=0.01)),
        ("rest", StopCriteria(kinetic_energy=None)),
    ):
        flow = film_on_a_slope()
        advance(flow, output_times(200.0, 5.0), stop=criteria)
        assert criteria.reason(flow) == name
        ends[name] = flow.elapsed_time
    # |U|^2 decays faster than |U|; the last films leave the grid much later.
    assert 15.0 < ends["kinetic_energy"] < ends["momentum"] < 45.0 < ends["rest"] < 200.0


def test_a_duration_that_comes_first_ends_the_run():
    flow = film_on_a_slope()
    criteria = StopCriteria(momentum=0.01)
    assert advance(flow, output_times(4.0, 1.0), stop=criteria) == 4.0
    assert criteria.reason(flow) is None and flow.kinetic_energy > 0.1 * flow.peak_kinetic_energy


# A run file for the film: its rasters are written next to it.
CONFIG = """
[dem]
path = "dem.asc"

[release]
raster = "release.asc"

[model]
rheology = "hydraulic"
basal_friction = "voellmy"
basal_friction_angle = {angle!r}
voellmy_xi = {xi!r}

[run]
duration = 200.0
output_interval = 2.0

[run.stop]
rest = false
kinetic_energy = false
momentum = 0.01

[output]
netcdf = "film.nc"
maps = false
checkpoint_interval = 0.0
"""


@pytest.fixture
def config(tmp_path):
    grid = film_grid()
    for name, field in (("dem", "topographic__elevation"), ("release", "granular_flow__depth")):
        (tmp_path / f"{name}.asc").write_text(esri_ascii.dump(grid, name=field))
    path = tmp_path / "film.toml"
    path.write_text(CONFIG.format(angle=FILM_MODEL["basal_friction_angle"], xi=FILM_XI))
    return path


def test_the_run_file_and_the_summary_say_when_and_why_the_run_ended(config, tmp_path):
    summary = runner.run(config, tmp_path / "out")
    ds = read_run(tmp_path / "out" / "film.nc")
    end = summary["simulated_time"]
    assert summary["end_reason"] == ds.attrs["end_reason"] == "momentum"
    assert ds.attrs["end_time"] == end == float(ds["time"][-1])
    assert 25.0 < end < 45.0
    assert ds.attrs["stop_criteria"] == summary["stop_criteria"] == (
        "momentum below 0.01 of its peak"
    )
    for name in ("moving_volume", "moving_max_speed"):
        assert ds.attrs[name] == summary[name] > 0.0, name
    # The series: the last frame is below 1 % of the peak, none before it.
    momentum, peak = ds["momentum"].values, ds.attrs["peak_momentum"]
    assert ds["momentum"].attrs["units"] == "kg m s-1"
    assert ds["kinetic_energy"].attrs["units"] == "J"
    assert momentum[-1] < 0.01 * peak <= momentum[1:-1].min()
    assert momentum.max() <= peak and ds["kinetic_energy"].values.max() <= (
        ds.attrs["peak_kinetic_energy"]
    )
    # The series are the totals of the frames' own fields.
    grid = film_grid()
    for k in (5, -1):
        flow = ShallowGranularFlow(grid, **FILM_MODEL)
        grid.at_node["granular_flow__depth"][:] = ds["depth"].values[k].ravel()
        grid.at_node["granular_flow__x_velocity"][:] = ds["x_velocity"].values[k].ravel()
        grid.at_node["granular_flow__y_velocity"][:] = ds["y_velocity"].values[k].ravel()
        energy, movement = totals_from_fields(flow)
        assert float(ds["kinetic_energy"][k]) == pytest.approx(energy, rel=1e-9)
        assert float(ds["momentum"][k]) == pytest.approx(movement, rel=1e-9)
    line = runner.format_summary(summary)[4]
    assert line.startswith(f"ended at t = {end:g} s: its momentum fell below")
    assert "still moving:" in line and "stop criteria: momentum below 0.01" in line


class Interrupted(Exception):
    """The end of a run interrupted by a test."""


def test_a_run_resumed_across_the_stop_ends_where_it_would_have_bit_for_bit(config, tmp_path):
    whole = runner.run(config, tmp_path / "whole")
    reference = read_run(tmp_path / "whole" / "film.nc")

    def interrupt(elapsed, duration):
        if elapsed >= 10.0:  # after the peak, long before the stop
            raise Interrupted

    folder = tmp_path / "out"
    with pytest.raises(Interrupted):
        runner.run(config, folder, progress=interrupt)
    assert read_run(folder / "film.nc")["time"].values[-1] == 10.0
    resumed = runner.run(config, folder, resume=True)
    assert resumed["resumed_from"] == 10.0
    assert resumed["simulated_time"] == whole["simulated_time"]
    assert_same_run(read_run(folder / "film.nc"), reference)
    for name in ("end_time", "end_reason", "peak_momentum", "peak_kinetic_energy",
                 "moving_volume", "moving_max_speed"):  # fmt: skip
        assert read_run(folder / "film.nc").attrs[name] == reference.attrs[name], name
    # Resuming the run that ended changes nothing: it meets its criterion at once.
    again = runner.run(config, folder, resume=True)
    assert again["steps"] == whole["steps"] and again["end_reason"] == "momentum"
    assert_same_run(read_run(folder / "film.nc"), reference)


@pytest.mark.parametrize(
    "table, message",
    [
        ("kinetic_energy = 0.0", "kinetic_energy must be a fraction of its peak, > 0 and < 1"),
        ("kinetic_energy = 1.0", "kinetic_energy must be a fraction of its peak"),
        ("momentum = -0.01", "momentum must be a fraction of its peak, > 0 and < 1, or None "
                             r"\(got -0.01\)"),
        ('momentum = "1 %"', r"momentum must be a fraction of its peak.*\(got '1 %'\)"),
        ("kinetic_energy = nan", r"kinetic_energy must be a fraction of its peak.*\(got nan\)"),
        ('rest = "yes"', r"rest must be true or false \(got 'yes'\)"),
        ("energy = 0.01", r"unknown stop criterion 'energy'; the criteria are rest, "
                          "kinetic_energy, momentum"),
    ],
)  # fmt: skip
def test_bad_stop_values_are_named(config, table, message):
    stop = "rest = false\nkinetic_energy = false\nmomentum = 0.01"
    config.write_text(config.read_text().replace(stop, table))
    with pytest.raises(ConfigError, match=r"film.toml': \[run.stop\]: " + message):
        runner.load_config(config)


def test_stop_at_rest_and_rest_together_are_refused(config):
    config.write_text(config.read_text().replace("[run.stop]", "stop_at_rest = true\n[run.stop]"))
    with pytest.raises(ConfigError, match="stop_at_rest and \\[run.stop\\] rest say the same"):
        runner.load_config(config)


def test_stop_at_rest_still_reads_as_the_rest_criterion(config):
    old, new = "[run.stop]\nrest = false\n", "stop_at_rest = false\n[run.stop]\n"
    config.write_text(config.read_text().replace(old, new))
    assert runner.load_config(config).stop == StopCriteria(
        rest=False, kinetic_energy=None, momentum=0.01
    )


@pytest.mark.parametrize("name", ["kinetic_energy", "momentum"])
@pytest.mark.parametrize("value", [0.0, 1.0, 2.0, -0.5, math.inf, "0.01", True])
def test_stop_criteria_refuse_a_fraction_outside_zero_to_one(name, value):
    with pytest.raises(ValueError, match=f"^{name} must be a fraction of its peak"):
        StopCriteria(**{name: value})


def test_the_command_line_sets_the_criteria(config, tmp_path, capsys):
    command = ["run", str(config), "--output", str(tmp_path / "out"), "--quiet"]
    assert cli.main([*command, "--stop", "momentum=false", "--stop", "kinetic_energy=0.01"]) == 0
    out = capsys.readouterr().out
    assert "its kinetic energy fell below" in out and "kinetic_energy below 0.01" in out
    assert read_run(tmp_path / "out" / "film.nc").attrs["end_reason"] == "kinetic_energy"
    assert cli.main([*command, "--stop", "momentum=2"]) == runner.BAD_INPUT
    assert "momentum must be a fraction of its peak, > 0 and < 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main([*command, "--stop", "momentum"])
    assert "expected CRITERION=VALUE, got 'momentum'" in capsys.readouterr().err
