"""A run killed mid-way leaves a readable file of complete frames, and resumes exactly.

A subprocess runs ``python -m landlab_granularflow run`` on the demo terrain
and is killed (SIGKILL) once at least two frames are on disk; the partial
file must open with xarray and netCDF4 and hold only complete frames, and
``--resume`` must end with the file of an uninterrupted run. Then the
recorder itself: what it streams, its final file, and what resume refuses.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr
from landlab import RasterModelGrid

import landlab_granularflow
from landlab_granularflow import Recorder
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow import cli
from landlab_granularflow import runner
from landlab_granularflow.demo import DEMO_CONFIG
from landlab_granularflow.io.netcdf import read_run
from landlab_granularflow.io.netcdf import write_run
from landlab_granularflow.runner import checkpoint_path

INTERVAL = 0.5
DURATION = 20.0
#: Frames of a complete run: t = 0, 0.5, ..., 20 s.
N_FRAMES = round(DURATION / INTERVAL) + 1
#: Longest wait for the first frames (the numba kernels may have to compile).
STARTUP_TIMEOUT = 600.0

# The demo's slope and release, kept moving past its stop (no stop
# criterion) so that the run lasts a few seconds of wall time, with a
# checkpoint at every frame so that a kill leaves one early.
CONFIG = """
[dem]
path = "{data}/demo_slope.asc"

[release]
raster = "{data}/demo_release.asc"

[model]
rheology = "savage_hutter"
basal_friction_angle = 22.0
internal_friction_angle = 32.0

[run]
duration = {duration}
output_interval = {interval}

[run.stop]
rest = false
kinetic_energy = false

[output]
netcdf = "slide.nc"
maps = false
checkpoint_interval = 0.0
"""


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    path = tmp_path_factory.mktemp("resume") / "slide.toml"
    data = Path(str(DEMO_CONFIG)).parent.as_posix()
    path.write_text(CONFIG.format(data=data, duration=DURATION, interval=INTERVAL))
    return path


@pytest.fixture(scope="module")
def uninterrupted(config):
    folder = config.parent / "uninterrupted"
    assert cli.main(["run", str(config), "--output", str(folder), "--quiet"]) == 0
    return read_run(folder / "slide.nc")


def start_run(config, folder, log):
    """Start ``python -m landlab_granularflow run`` on ``config``; its messages go to ``log``."""
    package_root = str(Path(landlab_granularflow.__file__).parent.parent)
    paths = [package_root, *filter(None, [os.environ.get("PYTHONPATH")])]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(paths)}
    command = [sys.executable, "-m", "landlab_granularflow", "run", str(config),
               "--output", str(folder), "--quiet"]  # fmt: skip
    with open(log, "w") as stream:
        return subprocess.Popen(command, env=env, stdout=stream, stderr=subprocess.STDOUT)


def frames_on_disk(netcdf):
    """Number of frames in the file at ``netcdf`` (0 while it does not exist)."""
    if not netcdf.is_file():
        return 0
    with netCDF4.Dataset(netcdf) as nc:
        return len(nc.dimensions["time"])


def kill_after_two_frames(process, netcdf, log):
    """SIGKILL ``process`` once ``netcdf`` and its checkpoint hold two frames or more."""
    deadline = time.monotonic() + STARTUP_TIMEOUT
    while not (checkpoint_path(netcdf).is_file() and frames_on_disk(netcdf) >= 2):
        if process.poll() is not None:
            pytest.fail(f"the run ended before it could be killed: {log.read_text()}")
        if time.monotonic() > deadline:
            process.kill()
            pytest.fail(f"no two frames on disk after {STARTUP_TIMEOUT:g} s")
        time.sleep(0.02)
    still_running = process.poll() is None
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert still_running, "the run had finished: make it longer"
    assert process.returncode == -signal.SIGKILL


def assert_same_run(ds, reference):
    """Every variable of ``ds`` equals that of ``reference`` bit for bit; attributes too."""
    assert set(ds.variables) == set(reference.variables)
    for name, variable in reference.variables.items():
        assert ds[name].dims == variable.dims, name
        assert ds[name].dtype == variable.dtype, name
        assert ds[name].values.tobytes() == variable.values.tobytes(), name
    # Attributes too, but for the time of writing in the history.
    xr.testing.assert_identical(ds.assign_attrs(history=""), reference.assign_attrs(history=""))


@pytest.fixture(scope="module")
def killed(config):
    """The output folder of a run killed after its second frame, and the partial file."""
    folder = config.parent / "killed"
    netcdf = folder / "slide.nc"
    log = config.parent / "killed.log"
    kill_after_two_frames(start_run(config, folder, log), netcdf, log)
    with xr.open_dataset(netcdf, decode_timedelta=False) as ds:
        partial = ds.load()
    return {"folder": folder, "netcdf": netcdf, "partial": partial}


def test_the_partial_file_opens_with_netcdf4_and_holds_complete_frames(killed):
    with netCDF4.Dataset(killed["netcdf"]) as nc:
        n_frames = len(nc.dimensions["time"])
        assert nc.dimensions["time"].isunlimited()
        times = nc["time"][:]
        for name in ("depth", "x_velocity", "y_velocity"):
            assert nc[name].shape[0] == n_frames, name
            assert np.all(np.isfinite(nc[name][:])), name
    assert 2 <= n_frames < N_FRAMES
    assert times.tolist() == [k * INTERVAL for k in range(n_frames)]


def test_the_partial_frames_are_those_of_the_uninterrupted_run(killed, uninterrupted):
    partial = killed["partial"]
    n_frames = partial.sizes["time"]
    assert partial["time"].values.tolist() == uninterrupted["time"].values[:n_frames].tolist()
    for name in ("depth", "x_velocity", "y_velocity"):
        expected = uninterrupted[name].values[:n_frames]
        assert partial[name].values.tobytes() == expected.tobytes(), name
    # The maps and the clock are those of the last complete frame.
    assert partial.attrs["elapsed_time"] == partial["time"].values[-1]
    peak = partial["depth"].max("time").values
    assert np.all(partial["max_depth"].values >= peak - 1e-12)
    assert partial["final_depth"].values.tobytes() == partial["depth"][-1].values.tobytes()


def test_resume_gives_the_file_of_an_uninterrupted_run(killed, uninterrupted, config, capsys):
    folder = killed["folder"]
    command = ["run", str(config), "--output", str(folder), "--quiet", "--resume"]
    assert cli.main(command) == 0
    assert "resumed from the checkpoint at t = " in capsys.readouterr().out
    resumed = read_run(killed["netcdf"])
    assert resumed["time"].values.tolist() == [k * INTERVAL for k in range(N_FRAMES)]
    assert_same_run(resumed, uninterrupted)
    assert sorted(path.name for path in folder.iterdir()) == ["slide.checkpoint.nc", "slide.nc"]


def test_with_checkpoints_by_wall_time_a_kill_leaves_the_file_of_the_start(config, tmp_path):
    # The default: the file at the start, then the file and a checkpoint
    # every 60 s of wall time; this run takes seconds, so a kill finds the start.
    by_wall_time = tmp_path / "slide.toml"
    text = config.read_text().replace("checkpoint_interval = 0.0\n", "")
    by_wall_time.write_text(text.replace(f"duration = {DURATION}", "duration = 100.0"))
    assert runner.load_config(by_wall_time).checkpoint_interval == 60.0
    folder, log = tmp_path / "out", tmp_path / "killed.log"
    netcdf = folder / "slide.nc"
    process = start_run(by_wall_time, folder, log)
    deadline = time.monotonic() + STARTUP_TIMEOUT
    while not netcdf.is_file():
        if process.poll() is not None or time.monotonic() > deadline:
            process.kill()
            pytest.fail(f"the run ended or stalled before it could be killed: {log.read_text()}")
        time.sleep(0.02)
    time.sleep(0.5)  # frames go on into the working copy
    still_running = process.poll() is None
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert still_running, "the run had finished: make it longer"
    with xr.open_dataset(netcdf, decode_timedelta=False) as ds:
        assert ds["time"].values.tolist() == [0.0]  # readable: the frame of the start
    assert not checkpoint_path(netcdf).is_file()  # so a resume starts again
    command = ["run", str(by_wall_time), "--quiet", "--output"]
    assert cli.main([*command, str(folder), "--resume"]) == 0
    assert cli.main([*command, str(tmp_path / "uninterrupted")]) == 0
    assert_same_run(read_run(netcdf), read_run(tmp_path / "uninterrupted" / "slide.nc"))


def test_resume_without_a_checkpoint_starts_again(config, tmp_path, capsys):
    command = ["run", str(config), "--output", str(tmp_path), "--resume", "--quiet"]
    assert cli.main([*command, "--duration", "1"]) == 0
    assert "resumed" not in capsys.readouterr().out
    assert read_run(tmp_path / "slide.nc")["time"].values.tolist() == [0.0, 0.5, 1.0]


def test_resuming_a_run_that_came_to_rest_changes_nothing(config, tmp_path):
    at_rest = tmp_path / "at_rest.toml"
    at_rest.write_text(config.read_text().replace("rest = false", "rest = true"))
    command = ["run", str(at_rest), "--output", str(tmp_path / "out"), "--quiet",
               "--duration", "60"]  # fmt: skip
    assert cli.main(command) == 0
    finished = read_run(tmp_path / "out" / "slide.nc")
    assert finished.attrs["elapsed_time"] < 60.0  # it stopped at rest
    assert cli.main([*command, "--resume"]) == 0
    assert_same_run(read_run(tmp_path / "out" / "slide.nc"), finished)


def test_resume_refuses_the_files_of_another_run(config, uninterrupted, tmp_path, capsys):
    folder = config.parent / "uninterrupted"
    other = tmp_path / "other.toml"
    other.write_text(config.read_text().replace("= 22.0", "= 24.0"))
    assert cli.main(["run", str(other), "--output", str(folder), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "recorded with other parameters" in err and "parameter_basal_friction_angle" in err


# -- the recorder: streamed frames, the final file, resuming ------------------


def slope_flow():
    """A block on a small walled slope, Savage-Hutter."""
    grid = RasterModelGrid((10, 24), xy_spacing=2.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_field("topographic__elevation", -0.6 * grid.x_of_node, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[(grid.x_of_node < 12.0) & (grid.status_at_node == 0)] = 1.0
    return ShallowGranularFlow(grid, basal_friction_angle=20.0)


def test_every_streamed_frame_is_on_disk_with_the_maps_of_its_time(tmp_path):
    path = tmp_path / "run.nc"
    with Recorder(slope_flow(), interval=0.5, path=path) as recorder:
        for _ in range(3):
            recorder.run(0.5)
            assert_same_run(read_run(path), recorder.to_dataset())
        assert (tmp_path / "run.nc.working").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_the_final_file_is_what_to_netcdf_writes(tmp_path):
    recorder = Recorder(slope_flow(), interval=0.5, path=tmp_path / "run.nc")
    recorder.run(1.5)
    recorder.close()
    recorder.to_netcdf(tmp_path / "written.nc")
    assert_same_run(read_run(tmp_path / "run.nc"), read_run(tmp_path / "written.nc"))
    with netCDF4.Dataset(tmp_path / "run.nc") as streamed, \
            netCDF4.Dataset(tmp_path / "written.nc") as written:  # fmt: skip
        assert streamed.dimensions["time"].isunlimited()
        for name, variable in written.variables.items():
            assert streamed[name].filters() == variable.filters(), name
            assert streamed[name].chunking() == variable.chunking(), name
            assert streamed[name].ncattrs() == variable.ncattrs(), name


def test_a_working_copy_left_by_a_killed_run_is_not_appended_to(tmp_path):
    path, working = tmp_path / "run.nc", tmp_path / "run.nc.working"
    with Recorder(slope_flow(), interval=0.5, path=path) as recorder:
        recorder.run(2.0)
        stale = working.read_bytes()  # five frames, as a killed run leaves them
    working.write_bytes(stale)
    with Recorder(slope_flow(), interval=0.5, path=path) as again:
        again.run(0.5)
        assert read_run(path)["time"].values.tolist() == [0.0, 0.5]


def test_resume_needs_every_frame_up_to_the_component(tmp_path):
    path = tmp_path / "run.nc"
    flow = slope_flow()
    with Recorder(flow, interval=0.5, path=path) as recorder:
        recorder.run(0.5)
    flow.run_one_step(1.0)  # past the output time 1.0 s without a frame
    with pytest.raises(ValueError, match=r"run.nc': it has no frame at 1.0 s, an output time"):
        Recorder.resume(flow, path)


def test_resume_needs_the_volume_series(tmp_path):
    path = tmp_path / "run.nc"
    with Recorder(slope_flow(), interval=0.5, path=path) as recorder:
        recorder.run(0.5)
    write_run(read_run(path).drop_vars("volume"), path)  # a file without the series
    with pytest.raises(ValueError, match=r"run.nc': it has no series \['volume'\] to continue"):
        Recorder.resume(slope_flow(), path)
