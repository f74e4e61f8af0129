"""Ensembles: sampling, members on a Dask cluster, failures, statistics, files, command."""

import dataclasses
import math

import numpy as np
import pytest
import xarray as xr

from landlab_granularflow import ensemble as ens
from landlab_granularflow import rheology
from landlab_granularflow import runner
from landlab_granularflow.demo import DEMO_CONFIG
from landlab_granularflow.io.netcdf import read_run
from landlab_granularflow.model_table import build_component_keywords

DURATION = 4.0  # s simulated: a member of the demo terrain takes a fraction of a second
nan = np.nan
SCALARS = [name for name in ens.SUMMARY_VARIABLES if name != "wall_time"]

CONFIG = """
[dem]
path = "{dem}"

[release]
polygon = [[40.0, 45.0], [60.0, 45.0], [60.0, 75.0], [40.0, 75.0]]
thickness = 1.5

[model]
basal_friction_angle = 22.0

[run]
duration = 4.0
output_interval = 2.0

[output]
maps = false

[ensemble]
members = 4
seed = 7
workers = 2
netcdf = "slides.nc"
depth_thresholds = [0.5]
pressure_thresholds = [1e4]

[ensemble.parameters]
basal_friction_angle = {{distribution = "uniform", low = 20.0, high = 24.0}}
release = ["base", "lower"]

[ensemble.releases.lower]
polygon = [[70.0, 45.0], [90.0, 45.0], [90.0, 75.0], [70.0, 75.0]]
thickness = 1.0
"""


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    with ens.local_cluster(2) as cluster, distributed.Client(cluster) as client:
        yield client


@pytest.fixture(scope="module")
def demo():
    return runner.load_config(DEMO_CONFIG, duration=DURATION)


@pytest.fixture
def config_file(tmp_path):
    path = tmp_path / "slides.toml"
    path.write_text(CONFIG.format(dem=DEMO_CONFIG.parent / "demo_slope.asc"))
    return path


def sampled(demo, size=4, seed=11):
    return ens.Ensemble(
        demo,
        {
            "basal_friction_angle": ens.Normal(22.0, 1.5, low=19.0, high=25.0),
            "release_thickness_factor": ens.Uniform(0.8, 1.2),
        },
        size=size,
        seed=seed,
    )


def assert_same_members(first, second):
    for name in ens.MEMBER_MAPS + tuple(SCALARS):
        assert np.array_equal(first[name].values, second[name].values, equal_nan=True), name
    for name in ("failed", "error"):
        assert first[name].values.tolist() == second[name].values.tolist(), name
    for name in first.coords:
        assert np.array_equal(first[name].values, second[name].values), name


# -- sampling --------------------------------------------------------------------


def test_sampling_is_reproducible_and_independent_of_size_and_other_parameters(demo):
    values = [m.parameters for m in sampled(demo, size=6, seed=11).members]
    assert values == [m.parameters for m in sampled(demo, size=6, seed=11).members]
    assert values != [m.parameters for m in sampled(demo, size=6, seed=12).members]
    # The first members of a larger ensemble are the smaller ensemble.
    assert values[:3] == [m.parameters for m in sampled(demo, size=3, seed=11).members]
    # Adding a parameter leaves the values of the others alone.
    more = ens.Ensemble(
        demo,
        {
            "basal_friction_angle": ens.Normal(22.0, 1.5, low=19.0, high=25.0),
            "voellmy_xi": ens.LogNormal(median=500.0, sigma=0.3),
            "release_thickness_factor": ens.Uniform(0.8, 1.2),
        },
        size=6,
        seed=11,
    )
    for member, before in zip(more.members, values, strict=True):
        assert {k: member.parameters[k] for k in before} == before


def test_sampled_values_are_pinned_for_a_seed():
    # The same seed gives these values on any machine (PCG64, SeedSequence,
    # and inverse CDFs in plain IEEE arithmetic).
    assert ens.Uniform(0.0, 1.0).sample(3, seed=2026, name="basal_friction_angle") == [
        0.36235709594254695,
        0.9111928054087751,
        0.49228670361877136,
    ]
    normal = ens.Normal(22.0, 1.5, low=19.0).sample(3, seed=2026, name="basal_friction_angle")
    assert normal == pytest.approx([21.52940697221032, 24.04121548639822, 22.014428054364895])


def test_distributions_have_their_shape():
    n = 2000
    uniform = np.array(ens.Uniform(20.0, 24.0).sample(n, seed=1))
    assert uniform.min() >= 20.0 and uniform.max() < 24.0
    assert abs(uniform.mean() - 22.0) < 0.1
    normal = np.array(ens.Normal(22.0, 1.5).sample(n, seed=2))
    assert abs(normal.mean() - 22.0) < 0.1 and abs(normal.std() - 1.5) < 0.1
    truncated = np.array(ens.Normal(22.0, 1.5, low=21.0, high=26.0).sample(n, seed=3))
    assert truncated.min() >= 21.0 and truncated.max() <= 26.0
    # Truncated, not clipped: no value piles up on the bound.
    assert np.count_nonzero(truncated == 21.0) == 0
    lognormal = np.array(ens.LogNormal(median=500.0, sigma=0.5).sample(n, seed=4))
    assert abs(np.median(lognormal) / 500.0 - 1.0) < 0.06
    assert abs(np.log(lognormal).std() - 0.5) < 0.03
    choice = ens.Choice(["savage_hutter", "hydraulic"], weights=[3.0, 1.0]).sample(n, seed=5)
    assert abs(choice.count("savage_hutter") / n - 0.75) < 0.03
    assert ens.LogNormal(mu=math.log(2.0), sigma=0.1).quantile(0.5) == pytest.approx(2.0)


@pytest.mark.parametrize(
    "parameters, keywords, message",
    [
        ({"friction": ens.Uniform(1, 2)}, {"size": 2}, "unknown ensemble parameter 'friction'"),
        ({"rheology": ens.Uniform(1, 2)}, {"size": 2}, "give it a choice distribution"),
        ({"rheology": ["sticky"]}, {"size": 2}, "rheology: unknown law 'sticky'"),
        ({"release": ["north"]}, {"size": 2}, "release: unknown release 'north'"),
        ({"voellmy_xi": ["a"]}, {"size": 2}, "voellmy_xi must be a number"),
        ({"voellmy_xi": ens.Uniform(1, 2)}, {"size": 0}, "size must be a positive number"),
        ({"voellmy_xi": ens.Uniform(1, 2)}, {"size": 2, "seed": -1}, "seed must be a non-neg"),
        ({"voellmy_xi": {"distribution": "normal", "mean": 1.0}}, {"size": 2}, "std"),
        ({"voellmy_xi": {"distribution": "uniform", "low": 1, "top": 2}}, {"size": 2}, "'top'"),
        (
            {"release_thickness": ens.Uniform(1, 2)},
            {"size": 2},
            "release(s) ['base'] are rasters",
        ),
        (
            {"release_volume": ens.Uniform(1, 2), "release_thickness_factor": ens.Uniform(1, 2)},
            {"size": 2},
            "vary at most one of",
        ),
        (None, {"members": [{"voellmy_xi": 1.0}, {"rheology": "hydraulic"}]}, "same parameters"),
    ],
)
def test_bad_ensembles_are_rejected_with_the_entry_named(demo, parameters, keywords, message):
    with pytest.raises(ValueError) as error:
        ens.Ensemble(demo, parameters, **keywords)
    assert message in str(error.value)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: ens.Normal(0.0, 1.0, low=9.0, high=10.0), "leave (almost) no probability"),
        (lambda: ens.LogNormal(median=1.0, sigma=0.5, low=-1.0), "LogNormal: low must be a pos"),
        (lambda: ens.Choice([1, 2], weights=[1.0]), "weights must be a list of 2 numbers"),
        (lambda: ens.Choice([1, 2], weights=[0.0, 0.0]), "not all 0"),
        (lambda: ens.Uniform(0.0, math.inf), "Uniform: high must be finite"),
    ],
)
def test_bad_distributions_are_rejected(make, message):
    with pytest.raises(ValueError) as error:
        make()
    assert message in str(error.value)


def test_members_apply_their_parameters(config_file):
    base = ens.load_ensemble(config_file).ensemble.base
    base.model["basal_friction"] = {"name": "voellmy", "voellmy_xi": 400.0}
    members = ens.Ensemble(
        base,
        members=[
            {"basal_friction_angle": 18.0, "release_thickness": 2.5, "release": "base"},
            {"basal_friction_angle": 26.0, "release_thickness": 0.5, "release": "lower"},
        ],
        releases={
            "lower": {
                "polygon": [[70, 45], [90, 45], [90, 75]],
                "thickness": 1.0,
                "thickness_is": "vertical",
            }
        },  # fmt: skip
    ).members
    first, second = (m.config for m in members)
    # A law given as a table ignores [model] numbers: the member sets the table's.
    assert first.model["basal_friction"] == {
        "name": "voellmy",
        "voellmy_xi": 400.0,
        "basal_friction_angle": 18.0,
    }
    assert second.model["basal_friction_angle"] == 26.0
    assert first.release["thickness"] == 2.5 and "polygon" in first.release
    assert second.release["thickness"] == 0.5 and second.release["thickness_is"] == "vertical"
    assert base.model["basal_friction"] == {"name": "voellmy", "voellmy_xi": 400.0}  # untouched


def test_every_quantity_a_law_declares_can_vary(demo):
    declared = {
        p.name: p
        for base in rheology.LAWS.values()
        for law in base.registry.values()
        for p in law.declared_parameters
    }
    quantities = {name for name, p in declared.items() if p.is_quantity} - {"gravity"}
    assert quantities <= ens.NUMERIC_PARAMETERS.keys()
    assert ens.NUMERIC_PARAMETERS["zeta1"] == ("degree", declared["zeta1"].doc)
    assert "switch" not in ens.NUMERIC_PARAMETERS  # a name, not a quantity
    base = dataclasses.replace(demo, model={"rheology": {"name": "hungr"}})
    members = ens.Ensemble(base, members=[{"loading_strain": 0.1, "zeta1": 21.0}]).members
    model = members[0].config.model
    # Only the table takes loading_strain; no law of the member takes zeta1, so it
    # stays in [model], where it is refused by name.
    assert model == {"rheology": {"name": "hungr", "loading_strain": 0.1}, "zeta1": 21.0}
    with pytest.raises(ValueError, match="zeta1: not a parameter of rheology Hungr"):
        build_component_keywords(model)


# -- running ---------------------------------------------------------------------


@pytest.mark.parametrize("duration, interval", [(4.0, 2.0), (0.3, 0.1)])
def test_a_member_is_the_run_of_its_configuration(config_file, tmp_path, duration, interval):
    # 0.3 s is not a multiple of 0.1 s in floating point: both step to the
    # output time 3 * 0.1 that the end is snapped onto.
    base = ens.load_ensemble(config_file).ensemble.base
    base = dataclasses.replace(base, duration=duration, output_interval=interval)
    member = ens.Ensemble(base, members=[{"release_thickness": 2.0}]).members[0]
    result = ens.run_member(member)
    summary = runner.run(member.config, tmp_path / "run")
    recorded = read_run(tmp_path / "run" / member.config.netcdf)
    for name in ens.MEMBER_MAPS:
        assert np.array_equal(result["maps"][name], recorded[name].values, equal_nan=True), name
    for name in ("released", "deposited", "runout_length", "reach_angle", "steps"):
        assert result["summary"][name] == summary[name], name
    assert result["summary"]["peak_speed"] == summary["max_speed"]


def test_release_volume_scales_the_release(demo):
    member = ens.Ensemble(demo, members=[{"release_volume": 500.0}]).members[0]
    summary = ens.run_member(member, maps=("max_depth",))["summary"]
    assert summary["released"] == pytest.approx(500.0, rel=1e-12)
    assert summary["deposited"] + summary["outflow"] == pytest.approx(500.0, rel=1e-12)


def test_cluster_members_equal_serial_members_bitwise(demo, client):
    ensemble = sampled(demo, size=4)
    calls = []
    on_cluster = ens.run_ensemble(ensemble, client=client, progress=lambda *a: calls.append(a))
    in_process = ens.run_serial(ensemble)
    assert_same_members(on_cluster, in_process)
    assert not on_cluster["failed"].any()
    assert sorted(calls) == [(1, 4, 0), (2, 4, 0), (3, 4, 0), (4, 4, 0)]
    assert on_cluster.sizes == {"member": 4, "y": 61, "x": 176}
    assert on_cluster["max_depth"].dims == ("member", "y", "x")
    assert on_cluster["basal_friction_angle"].dims == ("member",)
    assert on_cluster["basal_friction_angle"].attrs["units"] == "degree"
    assert "Normal(mean=22.0" in on_cluster["basal_friction_angle"].attrs["distribution"]
    factors = on_cluster["release_thickness_factor"].values
    np.testing.assert_allclose(
        on_cluster["released"].values, factors * on_cluster["released"].values[0] / factors[0]
    )
    assert on_cluster.attrs["seed"] == 11 and on_cluster.attrs["Conventions"] == "CF-1.8"


def test_a_failing_member_is_reported_and_the_others_complete(demo, client):
    angles = [20.0, 95.0, 24.0]  # 95 degrees: the component raises ValueError
    ensemble = ens.Ensemble(demo, members=[{"basal_friction_angle": a} for a in angles])
    ds = ens.run_ensemble(ensemble, client=client)
    assert ds["failed"].values.tolist() == [False, True, False]
    assert ds["error"].values[1] == (
        "ValueError: basal_friction_angle must be an angle in degrees in [0, 90) (got 95.0)"
    )
    assert ds["error"].values[0] == ds["error"].values[2] == ""
    assert ds["basal_friction_angle"].values[1] == 95.0
    assert np.isnan(ds["max_depth"].values[1]).all() and np.isnan(ds["runout_length"][1])
    for index in (0, 2):
        assert ds["max_depth"].values[index].max() > 0.5
        assert ds["runout_length"].values[index] > 0.0
    # Less friction, longer runout.
    assert ds["runout_length"].values[0] > ds["runout_length"].values[2]
    lines = ens.format_ensemble_summary(ds)
    assert lines[0] == "3 members: 2 run, 1 failed"
    assert lines[-1].startswith("failed: member 1 (basal_friction_angle=95): ValueError:")


def test_without_dask_the_error_names_the_extra(demo, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_distributed(name, *args, **kwargs):
        if name == "distributed":
            raise ImportError("No module named 'distributed'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    with pytest.raises(ImportError, match=r'pip install "landlab-granularflow\[dask\]"'):
        ens.run_ensemble(sampled(demo, size=1))


# -- statistics --------------------------------------------------------------------


@pytest.fixture
def by_hand():
    """Five members on a 1 x 4 grid; member 4 failed (its maps are NaN)."""
    depth = [[[0.0, 0.4, 1.2, 2.0]], [[0.0, 0.6, 0.9, 2.0]], [[0.0, 0.2, 1.5, 0.5]],
             [[0.0, 0.8, 0.7, 3.0]], [[nan, nan, nan, nan]]]  # fmt: skip
    pressure = [[[0.0, 5e3, 2e4, 1e4]]] * 4 + [[[nan] * 4]]
    arrival = [[[0.0, 1.0, nan, 4.0]], [[0.0, 2.0, nan, nan]], [[0.0, 3.0, 6.0, nan]],
               [[0.0, 4.0, nan, nan]], [[nan, nan, nan, nan]]]  # fmt: skip
    maps = ("member", "y", "x")
    return xr.Dataset(
        {
            "max_depth": (maps, depth, {"units": "m"}),
            "max_pressure": (maps, pressure, {"units": "Pa"}),
            "arrival_time": (maps, arrival, {"units": "s"}),
            "runout_length": ("member", [100.0, 140.0, 120.0, 130.0, nan], {"units": "m"}),
            "failed": ("member", [False, False, False, False, True]),
            "elevation": (("y", "x"), [[3.0, 2.0, 1.0, 0.0]]),
        },
        coords={"member": np.arange(5), "x": [0.0, 1.0, 2.0, 3.0], "y": [0.0]},
    )


def test_exceedance_probability_by_hand(by_hand):
    p = ens.exceedance_probability(by_hand, "max_depth", 0.5)
    assert p.dims == ("y", "x") and p.attrs["members_used"] == 4
    assert p.values.tolist() == [[0.0, 0.5, 1.0, 0.75]]  # 0.5 itself does not exceed 0.5
    several = ens.exceedance_probability(by_hand, "max_depth", [0.0, 1.0, 2.5])
    assert several.dims == ("threshold", "y", "x")
    assert several.values[:, 0].tolist() == [[0.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.5, 0.75],
                                             [0.0, 0.0, 0.0, 0.25]]  # fmt: skip
    assert several["threshold"].attrs["units"] == "m"
    pressure = ens.exceedance_probability(by_hand, "max_pressure", 1e4)
    assert pressure.values.tolist() == [[0.0, 0.0, 1.0, 0.0]]
    with pytest.raises(ValueError, match="variable must be a map of the members"):
        ens.exceedance_probability(by_hand, "runout_length", 1.0)


def test_arrival_time_quantiles_count_never_as_infinity(by_hand):
    q = ens.arrival_time_quantiles(by_hand, [0.0, 0.25, 0.5, 0.75, 1.0])
    assert q.dims == ("quantile", "y", "x") and q.attrs["members_used"] == 4
    expected = [
        [0.0, 1.0, 6.0, 4.0],  # the earliest arrival of any member
        [0.0, 1.0, 6.0, 4.0],  # a quarter of the members arrived
        [0.0, 2.0, nan, nan],  # half arrived at node 1; a quarter at most at 2 and 3
        [0.0, 3.0, nan, nan],
        [0.0, 4.0, nan, nan],  # all
    ]
    nan_free = np.nan_to_num(q.values[:, 0], nan=-1.0)
    assert nan_free.tolist() == np.nan_to_num(np.array(expected), nan=-1.0).tolist()


def test_runout_distribution_and_stored_statistics(by_hand):
    runout = ens.runout_distribution(by_hand, [0.0, 0.5, 1.0])
    assert runout.values.values.tolist() == [100.0, 120.0, 130.0, 140.0]
    assert runout.values["member"].values.tolist() == [0, 2, 3, 1]
    assert runout.quantiles.values.tolist() == [100.0, 125.0, 140.0]
    ds = ens.add_statistics(
        by_hand, depth_thresholds=[0.5, 1.0], pressure_thresholds=[1e4],
        arrival_quantiles=[0.5], runout_quantiles=[0.5],
    )  # fmt: skip
    assert ds["max_depth_exceedance"].dims == ("max_depth_threshold", "y", "x")
    assert ds["max_depth_exceedance"].values[0].tolist() == [[0.0, 0.5, 1.0, 0.75]]
    assert ds["max_pressure_exceedance"].dims == ("max_pressure_threshold", "y", "x")
    assert ds["arrival_time_quantile"].dims == ("arrival_quantile", "y", "x")
    assert ds["runout_length_quantile"].values.tolist() == [125.0]


def test_statistics_of_an_ensemble_that_all_failed(by_hand):
    failed = by_hand.assign(failed=("member", [True] * 5))
    assert np.isnan(ens.exceedance_probability(failed, "max_depth", 0.5)).all()
    assert np.isnan(ens.arrival_time_quantiles(failed, 0.5)).all()
    assert np.isnan(ens.runout_distribution(failed).quantiles).all()


# -- files and the command line ------------------------------------------------------


def test_netcdf_round_trip(by_hand, tmp_path):
    ds = by_hand.assign(
        error=("member", ["", "", "", "", "ValueError: no"]),
        rheology=("member", ["hydraulic"] * 5),
    ).set_coords("rheology")
    ds = ens.add_statistics(ds, depth_thresholds=[0.5])
    back = ens.read_ensemble(ens.write_ensemble(ds, tmp_path / "e.nc"))
    assert back["failed"].dtype == bool and back["failed"].values.tolist() == [False] * 4 + [True]
    assert str(back["error"].values[4]) == "ValueError: no"
    assert back["rheology"].values.tolist() == ["hydraulic"] * 5
    assert back["max_depth"].attrs["units"] == "m"
    for name in ("max_depth", "arrival_time", "max_depth_exceedance"):
        assert np.array_equal(back[name].values, ds[name].values, equal_nan=True), name


def test_config_file_reads_the_ensemble_table(config_file):
    settings = ens.load_ensemble(config_file, duration=2.0)
    ensemble = settings.ensemble
    assert len(ensemble) == 4 and ensemble.seed == 7 and settings.workers == 2
    assert ensemble.base.duration == 2.0
    assert ensemble.base.dem["path"] == DEMO_CONFIG.parent / "demo_slope.asc"
    assert settings.depth_thresholds == (0.5,) and settings.pressure_thresholds == (1e4,)
    assert set(ensemble.releases) == {"base", "lower"}
    assert ensemble.releases["lower"]["thickness_is"] == "bed_normal"
    assert {m.parameters["release"] for m in ensemble.members} <= {"base", "lower"}
    assert ens.load_ensemble(config_file, size=9, seed=8).ensemble.seed == 8
    assert len(ens.load_ensemble(config_file, size=9).ensemble) == 9


def test_config_file_with_listed_members(config_file):
    text = config_file.read_text().split("[ensemble]")[0]
    config_file.write_text(
        text + "[ensemble]\nworkers = 0\n\n[[ensemble.member]]\nrheology = 'hydraulic'\n"
        "\n[[ensemble.member]]\nrheology = {name = 'savage_hutter', switch = 'componentwise'}\n"
    )
    ensemble = ens.load_ensemble(config_file).ensemble
    assert [m.config.model["rheology"] for m in ensemble.members] == [
        "hydraulic",
        {"name": "savage_hutter", "switch": "componentwise"},
    ]
    assert ensemble.seed is None


def test_cli_runs_an_ensemble_on_a_scheduler(config_file, client, tmp_path, capsys):
    output = tmp_path / "out"
    address = client.cluster.scheduler_address
    status = ens.main_ensemble([str(config_file), "--scheduler", address, "--output", str(output)])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "4/4 members (0 failed)" in captured.err  # the progress bar reached the end
    assert "4 members: 4 run, 0 failed" in captured.out
    assert "runout length, m: min" in captured.out
    assert (output / "exceedance_max_depth_0.5m.png").is_file()
    assert (output / "exceedance_max_pressure_10000Pa.png").is_file()
    ds = ens.read_ensemble(output / "slides.nc")
    assert ds["max_depth_exceedance"].dims == ("max_depth_threshold", "y", "x")
    assert ds["release"].values.tolist() == [
        m.parameters["release"] for m in ens.load_ensemble(config_file).ensemble.members
    ]


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda text: text.replace("members = 4", "members = -1"), "size must be a positive"),
        (lambda text: text.replace("seed = 7", "colour = 7"), "unknown entry ['colour']"),
        (lambda text: text.replace('"uniform"', '"gamma"'), "distribution must be one of"),
        (lambda text: text.replace('"lower"]', '"upper"]'), "unknown release 'upper'"),
        (lambda text: text.replace("thickness = 1.0\n", ""), "[ensemble.releases.lower] with"),
        (lambda text: text.split("[ensemble]")[0], "has no [ensemble] table"),
        (lambda text: text.replace("[run]", "[runs]"), "unknown table [runs]"),
        (lambda text: text.replace("demo_slope.asc", "missing.asc"), "missing.asc"),
    ],
)
def test_cli_bad_input_exits_with_a_clear_message(config_file, capsys, edit, message):
    config_file.write_text(edit(config_file.read_text()))
    assert ens.main_ensemble([str(config_file), "--quiet", "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("granularflow: error:") and message in err, err
    assert str(config_file) in err or "missing.asc" in message


def test_listed_members_run_in_this_process_with_workers_0(demo, tmp_path, capsys):
    path = tmp_path / "listed.toml"
    path.write_text(
        DEMO_CONFIG.read_text().replace('"demo_', f'"{DEMO_CONFIG.parent}/demo_')
        + "\n[ensemble]\nworkers = 0\nmaps = false\n"
        "[[ensemble.member]]\nbasal_friction_angle = 24.0\n"
        "[[ensemble.member]]\nbasal_friction_angle = 120.0\n"
    )
    assert ens.main_ensemble([str(path), "--duration", "2", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "2 members: 1 run, 1 failed" in out and "failed: member 1" in out
    ds = ens.read_ensemble(tmp_path / "listed-ensemble" / "ensemble.nc")
    assert ds["failed"].values.tolist() == [False, True]
    assert dataclasses.is_dataclass(ens.load_ensemble(path).ensemble.base)
