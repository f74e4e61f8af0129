"""The component's BMI passes the CSDMS bmi-tester and matches a direct run."""

import shutil
import subprocess
import sys

import numpy as np
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.bmi import EXAMPLE_CONFIG
from landlab_granularflow.bmi import BmiShallowGranularFlow


def test_bmi_tester_passes(tmp_path):
    shutil.copy(EXAMPLE_CONFIG, tmp_path / "config.yaml")
    result = subprocess.run(
        [
            sys.executable, "-m", "bmi_tester", "landlab_granularflow.bmi:BmiShallowGranularFlow",
            f"--root-dir={tmp_path}", "--config-file=config.yaml",
        ],  # fmt: skip
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    summary = result.stdout.strip().splitlines()[-1]
    assert " passed" in summary and "failed" not in summary and "error" not in summary


def test_bmi_run_equals_a_direct_run():
    model = BmiShallowGranularFlow()
    model.initialize(str(EXAMPLE_CONFIG))
    shape = tuple(model.get_grid_shape(0, np.empty(2, dtype=int)))
    release = np.zeros(shape)
    release[8:12, 4:8] = 1.5
    model.set_value("granular_flow__depth", release.ravel())
    model.update_until(3.0)
    via_bmi = model.get_value("granular_flow__depth", np.empty(release.size))

    grid = RasterModelGrid(shape, xy_spacing=5.0)
    grid.add_field("topographic__elevation", -0.5 * grid.x_of_node, at="node")
    grid.add_field("granular_flow__depth", release.ravel().copy(), at="node")
    flow = ShallowGranularFlow(
        grid, rheology="savage_hutter", basal_friction_angle=20.0, internal_friction_angle=30.0
    )
    for _ in range(3):
        flow.run_one_step(1.0)
    assert via_bmi.max() > 0.1
    np.testing.assert_array_equal(via_bmi, grid.at_node["granular_flow__depth"])
