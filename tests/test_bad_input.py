"""Bad input ends with an error that names the input and what would be valid.

The items of the robustness issue that other files do not test yet: through
``granularflow run`` (configuration entries of a wrong type or range,
unknown entries, law names, rasters that do not fit the DEM, a DEM with
NoData holes or a bad cell size) and through the component and the recorder
(non-raster grids, missing fields, density, cell size, mu above the mu(I)
bound, a NaN dt or duration). A numerical breakdown ends the command with
its diagnostic. The ``format`` and ``mask`` entries, which could not be
used before these checks, are read as documented.
"""

import math

import numpy as np
import pytest
from landlab import FieldError
from landlab import HexModelGrid
from landlab import NodeStatus
from landlab import RadialModelGrid
from landlab import RasterModelGrid
from landlab.io import esri_ascii

from landlab_granularflow import Hungr
from landlab_granularflow import MuI
from landlab_granularflow import NumericalInstabilityError
from landlab_granularflow import Recorder
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow import cli
from landlab_granularflow import runner

SHAPE = (12, 20)
SPACING = 2.0
#: A run of two seconds on :func:`write_rasters`' slope, released from a raster.
CONFIG = """
[dem]
path = "dem.asc"

[release]
raster = "release.asc"

[model]
rheology = "savage_hutter"
basal_friction_angle = 20.0

[run]
duration = 2.0
output_interval = 1.0

[output]
netcdf = "run.nc"
maps = false
"""
#: The raster release as a polygon (m, the DEM's coordinates).
POLYGON = "polygon = [[6.0, 8.0], [14.0, 8.0], [14.0, 16.0], [6.0, 16.0]]\nthickness = 1.0"


def slope_grid(shape=SHAPE, spacing=SPACING):
    """A slope falling to +x in a shallow valley, with a 1.5 m thick block on it."""
    grid = RasterModelGrid(shape, xy_spacing=spacing)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", 0.6 * (40.0 - x) + 0.02 * (y - 11.0) ** 2, at="node")
    block = (x >= 6.0) & (x <= 14.0) & (y >= 8.0) & (y <= 16.0)
    grid.add_field("thickness", np.where(block, 1.5, 0.0), at="node")
    return grid


def write_raster(path, grid, name, nodata_at=()):
    values = grid.at_node[name].copy()
    values[list(nodata_at)] = -9999.0
    grid.at_node[f"{name}_written"] = values
    path.write_text(esri_ascii.dump(grid, name=f"{name}_written", nodata_value=-9999))
    return path


@pytest.fixture
def config(tmp_path):
    grid = slope_grid()
    write_raster(tmp_path / "dem.asc", grid, "topographic__elevation")
    write_raster(tmp_path / "release.asc", grid, "thickness")
    path = tmp_path / "run.toml"
    path.write_text(CONFIG)
    return path


def edited(config, *replacements):
    """``config`` with each ``(old, new)`` text replaced (each old text must be there)."""
    text = config.read_text()
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new)
    config.write_text(text)
    return config


def run_command(config, capsys):
    """Exit status and standard error of ``granularflow run CONFIG --quiet``."""
    status = cli.main(["run", str(config), "--quiet"])
    return status, capsys.readouterr().err


# -- configuration files ------------------------------------------------------

RUN = "output_interval = 1.0"
RELEASE = 'raster = "release.asc"'
MODEL = "basal_friction_angle = 20.0"


@pytest.mark.parametrize(
    "replacements, message",
    [
        # wrong types and ranges in [run]
        ([("duration = 2.0", 'duration = "ten"')],
         "[run] duration must be positive: a number of seconds > 0 (got 'ten')"),
        ([(RUN, "output_interval = nan")],
         "[run] output_interval must be positive: a number of seconds > 0 (got nan)"),
        ([(RUN, f'{RUN}\nstop_at_rest = "yes"')],
         "[run] stop_at_rest must be true or false (got 'yes')"),
        # unknown entries
        ([(RUN, f"{RUN}\ndurations = 5.0")],
         "unknown entry ['durations'] in [run]; allowed: ['duration', 'output_interval', "
         "'stop', 'stop_at_rest']"),
        ([(RELEASE, f"{RELEASE}\nheight = 1.0")], "unknown entry ['height'] in [release]"),
        ([('path = "dem.asc"', 'path = "dem.asc"\nresolution = 2.0')],
         "unknown entry ['resolution'] in [dem]; allowed: ['band', 'format', 'nodata', "
         "'nodata_value', 'path', 'variable']"),
        # the release: negative, NaN or not a number; conventions and polygons
        ([(RELEASE, POLYGON.replace("1.0", "[1, 2]"))],
         "[release] thickness must be a thickness in m, a number >= 0 (got [1, 2])"),
        ([(RELEASE, POLYGON.replace("1.0", "-2.0"))],
         "[release] thickness must be a thickness in m, a number >= 0 (got -2.0)"),
        ([(RELEASE, POLYGON.replace("1.0", "nan"))],
         "[release] thickness must be a thickness in m, a number >= 0 (got nan)"),
        ([(RELEASE, f'{RELEASE}\nthickness_is = "normal"')],
         "[release] thickness_is must be one of ['bed_normal', 'vertical'] (got 'normal')"),
        ([(RELEASE, "polygon = [[6.0, 8.0, 1.0]]\nthickness = 1.0")],
         "[release] polygon must be a polygon file (a string) or a list of [x, y] vertices"),
        # [dem] and [output]
        ([('path = "dem.asc"', 'path = "dem.asc"\nband = 0')],
         "[dem] band must be a band number, an integer >= 1 (got 0)"),
        ([('path = "dem.asc"', 'path = "dem.asc"\nformat = "png"')],
         "[dem] format must be one of ['esri_ascii', 'geotiff', 'netcdf'] (got 'png')"),
        ([('path = "dem.asc"', 'path = "dem.asc"\nnodata = "closed"')],
         "[dem] nodata must be one of ['open', 'wall'] (a NoData value goes in nodata_value) "
         "(got 'closed')"),
        ([('path = "dem.asc"', 'path = "dem.asc"\nnodata = -9999.0')],
         "[dem] nodata must be one of ['open', 'wall'] (a NoData value goes in nodata_value) "
         "(got -9999.0)"),
        ([('path = "dem.asc"', 'path = "dem.asc"\nnodata_value = "none"')],
         "[dem] nodata_value must be a finite number (got 'none')"),
        ([(RELEASE, POLYGON.replace("thickness = 1.0", 'thickness_attribute = ""'))],
         "[release] thickness_attribute must be a name (a string) (got '')"),
        ([(RELEASE, POLYGON + '\nthickness_attribute = "h"')],
         "[release] takes a thickness or a thickness_attribute, not both"),
        ([(RELEASE, f'{RELEASE}\nthickness_attribute = "h"')],
         "[release] thickness_attribute is for a polygon, not a raster"),
        ([(RELEASE, POLYGON.replace("\nthickness = 1.0", ""))],
         "[release] with a polygon needs a thickness, m (or a thickness_attribute)"),
        ([("maps = false", "maps = 1")], "[output] maps must be true or false (got 1)"),
        ([('netcdf = "run.nc"', "netcdf = 3")],
         "[output] netcdf must be a file path (a string) (got 3)"),
        # [model]: types from the component's defaults, then the component's checks
        ([(MODEL, f'{MODEL}\ndensity = "dense"')],
         "[model] density must be a number (got 'dense')"),
        ([(MODEL, f'{MODEL}\ncentripetal_friction = "no"')],
         "[model] centripetal_friction must be true or false (got 'no')"),
        # numerical options are [model] entries too, checked as the options' defaults
        ([(MODEL, f'{MODEL}\ncfl = "fast"')], "[model] cfl must be a number (got 'fast')"),
        ([(MODEL, f"{MODEL}\nactive_region = 1")],
         "[model] active_region must be true or false (got 1)"),
        ([(MODEL, f"{MODEL}\ncfl = 0.7")], "cfl must be in (0, 0.5] for positivity (got 0.7)"),
        ([(MODEL, f"{MODEL}\nclf = 0.3")], "[model] clf: unknown keyword (did you mean cfl?)"),
        ([('rheology = "savage_hutter"', "rheology = 3")],
         "[model] rheology must be a name or a table with a name (got 3)"),
        ([('rheology = "savage_hutter"', 'rheology = "bingham"')],
         "unknown rheology 'bingham'; choose one of ['hungr', 'hydraulic', 'mu_i', "
         "'savage_hutter']"),
        ([(MODEL, f'{MODEL}\nbasal_friction = "glue"')],
         "unknown basal_friction 'glue'; choose one of ['coulomb', 'mu_i', "
         "'pouliquen_forterre', 'voellmy']"),
        ([('rheology = "savage_hutter"', 'rheology = {name = "mu_i", mu_s = 0.9, mu_2 = 0.9}')],
         "[model] rheology 'mu_i': mu_s must be below sqrt(3)/2 = 0.8660 (got 0.9)"),
        ([(MODEL, "basal_friction_angle = 35.0\ninternal_friction_angle = 30.0")],
         "must not exceed internal_friction_angle"),
        ([(MODEL, f"{MODEL}\nreference_slope = 95.0")],
         "reference_slope must be an angle in degrees in [0, 90) (got 95.0)"),
        ([(MODEL, f"{MODEL}\ndensity = -5.0")], "density must be a positive number (got -5.0)"),
        # a law parameter that neither law takes, misspelt keywords in [model] and in a
        # law's table, a law's own parameter by name and of the wrong type
        ([('rheology = "savage_hutter"', 'rheology = "hydraulic"'),
          (MODEL, f'{MODEL}\nbasal_friction = "pouliquen_forterre"')],
         "[model] basal_friction_angle: not a parameter of rheology 'hydraulic' or "
         "basal_friction 'pouliquen_forterre'"),
        ([(MODEL, f"{MODEL}\nvoellmy_xi = 500.0")],
         "voellmy_xi: not a parameter of rheology 'savage_hutter' or basal_friction 'coulomb'"),
        ([(MODEL, "basal_fricton_angle = 20.0")],
         "[model] basal_fricton_angle: unknown keyword (did you mean basal_friction_angle?)"),
        ([(MODEL, f"{MODEL}\ndensty = 1800.0")],
         "[model] densty: unknown keyword (did you mean density?)"),
        ([('rheology = "savage_hutter"', 'rheology = {name = "hungr", loading_stran = 0.1}')],
         "[model] rheology 'hungr': loading_stran: not a parameter of Hungr (did you mean "
         "loading_strain"),
        ([(MODEL, f"{MODEL}\nzeta1 = 21.0")],
         "zeta1: not a parameter of rheology 'savage_hutter' or basal_friction 'coulomb'"),
        ([(MODEL, f'{MODEL}\nbasal_friction = "pouliquen_forterre"\nzeta1 = "steep"')],
         "[model] zeta1 must be a number (got 'steep')"),
    ],
)  # fmt: skip
def test_a_bad_configuration_is_named(config, capsys, replacements, message):
    status, err = run_command(edited(config, *replacements), capsys)
    assert status == cli.BAD_INPUT
    assert err.startswith("granularflow: error:") and message in err, err


def test_duration_override_is_checked_like_the_file(config):
    with pytest.raises(runner.ConfigError, match=r"\[run\] duration must be positive"):
        runner.load_config(config, duration=math.nan)


# -- rasters that do not fit the DEM, and bad DEMs ----------------------------


@pytest.mark.parametrize(
    "kind, grid, message",
    [
        ("raster", slope_grid(shape=(10, 20)),
         "thickness raster '{path}' does not match the grid: shape (10, 20), grid (12, 20)"),
        ("mask", slope_grid(spacing=4.0), "release mask '{path}' does not match the grid: spacing"),
    ],
)  # fmt: skip
def test_a_raster_that_does_not_fit_the_dem_is_named(config, capsys, kind, grid, message):
    path = write_raster(config.parent / "other.asc", grid, "thickness")
    entry = f'{kind} = "other.asc"' + ("\nthickness = 1.0" if kind == "mask" else "")
    status, err = run_command(edited(config, (RELEASE, entry)), capsys)
    assert status == cli.BAD_INPUT
    assert message.format(path=path) in err, err


def test_a_negative_release_raster_names_the_node(config, capsys):
    grid = slope_grid()
    grid.at_node["thickness"][grid.core_nodes[7]] = -1.0
    write_raster(config.parent / "release.asc", grid, "thickness")
    status, err = run_command(config, capsys)
    assert status == cli.BAD_INPUT
    node = grid.core_nodes[7]
    assert f"thickness must be finite and >= 0 m at the released nodes (node {node}: -1.0)" in err


@pytest.mark.parametrize("cell_size", ["0.0", "-2.0"])
def test_a_dem_cell_size_must_be_positive(config, capsys, cell_size):
    dem = config.parent / "dem.asc"
    dem.write_text(dem.read_text().replace("CELLSIZE 2.0", f"CELLSIZE {cell_size}"))
    status, err = run_command(config, capsys)
    assert status == cli.BAD_INPUT
    assert f"cell size must be greater than zero ({cell_size})" in err, err


@pytest.mark.parametrize(
    "nodata, status, line",
    [
        (None, NodeStatus.FIXED_VALUE,
         "3 open node(s) inside the grid's edges (DEM cells without data): material that "
         "reaches them leaves the grid"),
        ("wall", NodeStatus.CLOSED, "3 node(s) without DEM data (NoData or NaN) closed as walls"),
    ],
)  # fmt: skip
def test_nodata_holes_in_the_dem_are_open_or_walls_and_reported(config, nodata, status, line):
    grid = slope_grid()
    holes = [int(np.ravel_multi_index(cell, SHAPE)) for cell in [(6, 9), (7, 12), (3, 15)]]
    write_raster(config.parent / "dem.asc", grid, "topographic__elevation", nodata_at=holes)
    if nodata is not None:
        edited(config, ('path = "dem.asc"', f'path = "dem.asc"\nnodata = "{nodata}"'))
    built, _, _ = runner.build_run(runner.load_config(config))
    assert np.all(built.status_at_node[holes] == status)
    summary = runner.run(config)
    assert summary["closed_nodes"] + summary["open_inside"] == 3
    assert line in runner.format_summary(summary)
    assert summary["volume_error"] < 1e-12


def test_a_dem_format_and_a_mask_raster_are_read(config):
    (config.parent / "dem.asc").rename(config.parent / "dem.txt")
    grid = slope_grid()
    grid.at_node["thickness"] = (grid.at_node["thickness"] > 0.0).astype(float)  # 0/1
    write_raster(config.parent / "zone.asc", grid, "thickness", nodata_at=[0])
    edited(config, ('path = "dem.asc"', 'path = "dem.txt"\nformat = "esri_ascii"'),
           (RELEASE, 'mask = "zone.asc"\nthickness = 0.5'))  # fmt: skip
    built, flow, released = runner.build_run(runner.load_config(config))
    depth = built.at_node["granular_flow__depth"]
    np.testing.assert_array_equal(depth > 0.0, grid.at_node["thickness"] > 0.0)
    assert released == pytest.approx(flow.total_volume, rel=1e-12)


def test_numerical_options_in_the_model_table_reach_the_component(config):
    edited(config, (MODEL, f'{MODEL}\ncfl = 0.3\ndtype = "float32"'))
    _, flow, _ = runner.build_run(runner.load_config(config))
    assert (flow.options.cfl, flow.options.dtype, flow.options.arrival_depth) == (
        0.3, "float32", 0.01,
    )  # fmt: skip


# -- the component and the recorder -------------------------------------------


def flat_grid(grid=None):
    """``grid`` (default a raster of 6 x 7 nodes), flat, with 1 m of material on its core."""
    grid = RasterModelGrid((6, 7), xy_spacing=SPACING) if grid is None else grid
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")[grid.core_nodes] = 1.0
    return grid


@pytest.mark.parametrize(
    "grid, name", [(HexModelGrid((4, 4)), "HexModelGrid"), (RadialModelGrid(2), "RadialModelGrid")]
)
def test_a_grid_that_is_not_raster_is_named(grid, name):
    with pytest.raises(ValueError, match=rf"needs a RasterModelGrid \(got {name}\)"):
        ShallowGranularFlow(flat_grid(grid))


@pytest.mark.parametrize("at", [None, "link"])
def test_missing_elevation_is_named_with_where_it_belongs(at):
    grid = RasterModelGrid((6, 7))
    grid.add_zeros("granular_flow__depth", at="node")
    if at is not None:
        grid.add_zeros("topographic__elevation", at=at)
    with pytest.raises(FieldError, match="missing required input field: topographic__elevation "
                                         "at node"):  # fmt: skip
        ShallowGranularFlow(grid)


@pytest.mark.parametrize(
    "keywords, named",
    [
        ({"rheology": "hydraulic", "basal_friction": "pouliquen_forterre",
          "basal_friction_angle": 30.0}, "basal_friction_angle"),
        ({"rheology": "hydraulic", "internal_friction_angle": 35.0}, "internal_friction_angle"),
        ({"basal_friction": "coulomb", "voellmy_xi": 500.0}, "voellmy_xi"),
        ({"rheology": "hydraulic", "basal_friction": "mu_i", "voellmy_xi": 500.0,
          "basal_friction_angle": 25.0}, "basal_friction_angle, voellmy_xi"),
    ],
)  # fmt: skip
def test_a_law_parameter_no_law_takes_is_named(keywords, named):
    with pytest.raises(ValueError, match=f"^{named}: not a parameter of rheology"):
        ShallowGranularFlow(flat_grid(), **keywords)


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"basal_fricton_angle": 25.0},
         "basal_fricton_angle: unknown keyword (did you mean basal_friction_angle?)"),
        ({"densty": 1800.0}, "densty: unknown keyword (did you mean density?)"),
    ],
)  # fmt: skip
def test_a_misspelt_keyword_is_named(keywords, message):
    with pytest.raises(ValueError) as error:
        ShallowGranularFlow(flat_grid(), **keywords)
    assert str(error.value).startswith(message), error.value


def test_a_misspelt_parameter_of_a_law_is_named():
    with pytest.raises(ValueError, match=r"^loading_stran: not a parameter of Hungr"):
        Hungr(loading_stran=0.1)


def test_none_leaves_a_law_parameter_at_its_default():
    flow = ShallowGranularFlow(flat_grid(), basal_friction_angle=None, voellmy_xi=None)
    assert flow.parameters["basal_friction_angle"] == 20.0
    with pytest.raises(ValueError, match="^basal_fricton_angle: unknown keyword"):
        ShallowGranularFlow(flat_grid(), basal_fricton_angle=None)


def test_a_law_selected_by_name_takes_its_own_parameters_as_keywords():
    flow = ShallowGranularFlow(
        flat_grid(), rheology="hydraulic", basal_friction="pouliquen_forterre", zeta1=21.5
    )
    assert flow.basal_friction.parameters()["zeta1"] == 21.5
    assert flow.parameters["basal_zeta1"] == 21.5


@pytest.mark.parametrize("density", [0.0, -2000.0, math.nan, math.inf])
def test_density_must_be_positive(density):
    with pytest.raises(ValueError, match=rf"density must be a positive number \(got {density}\)"):
        ShallowGranularFlow(flat_grid(), density=density)


@pytest.mark.parametrize("spacing", [0.0, -2.0])
def test_cell_size_must_be_positive(spacing):
    grid = flat_grid(RasterModelGrid((6, 7), xy_spacing=spacing))
    with pytest.raises(ValueError, match="spacing"):
        ShallowGranularFlow(grid).run_one_step(0.1)


def test_mu_above_the_mu_i_bound_is_refused():
    with pytest.raises(ValueError, match=r"mu_s must be below sqrt\(3\)/2 = 0.8660 \(got 0.9\)"):
        ShallowGranularFlow(flat_grid(), rheology=MuI(mu_s=0.9, mu_2=0.9))


@pytest.mark.parametrize("dt", [math.nan, -1.0])
def test_dt_must_be_a_finite_non_negative_number(dt):
    flow = ShallowGranularFlow(flat_grid())
    with pytest.raises(ValueError, match=rf"dt must be a finite, non-negative number of seconds "
                                         rf"\(got {dt}\)"):  # fmt: skip
        flow.run_one_step(dt)
    assert flow.elapsed_time == 0.0


def test_recorder_duration_must_be_a_finite_non_negative_number():
    recorder = Recorder(ShallowGranularFlow(flat_grid()), interval=1.0)
    with pytest.raises(ValueError, match=r"duration must be a finite, non-negative number of "
                                         r"seconds \(got nan\)"):  # fmt: skip
        recorder.run(math.nan)


# -- faults ---------------------------------------------------------------------


def test_a_numerical_breakdown_ends_the_command_with_its_diagnostic(config, capsys, monkeypatch):
    diagnostic = "numerical instability at t = 1.5 s: a non-finite state at node 42"

    def breaks_down(*args, **kwargs):
        raise NumericalInstabilityError(diagnostic, 1.5, 42)

    monkeypatch.setattr(runner, "run", breaks_down)
    status, err = run_command(config, capsys)
    assert status == cli.FAILED
    assert diagnostic in err and "the frames before it are in" in err
