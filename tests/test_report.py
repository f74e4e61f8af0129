"""The one-page report: its maps, summary numbers, the profile and runout point, the files."""

import math

import matplotlib
import numpy as np
import pytest

from landlab_granularflow.analysis import report_figure
from landlab_granularflow.analysis import runout
from landlab_granularflow.analysis import summary_lines
from landlab_granularflow.analysis import write_report
from landlab_granularflow.analysis.report import REPORT_MAPS

from .synthetic_runs import ORIGIN
from .synthetic_runs import plane
from .synthetic_runs import synthetic_run

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

SHAPE = (21, 41)
X0, Y0 = ORIGIN
PATH = [(X0, Y0 + 20.0), (X0 + 80.0, Y0 + 20.0)]


@pytest.fixture
def run():
    release = np.zeros(SHAPE, dtype=bool)
    release[8:13, 3:6] = True  # x = 6..10 m
    depth = np.zeros(SHAPE)
    depth[8:13, 3:21] = 1.5  # 90 nodes of 4 m2
    pressure = np.where(depth > 0.0, 4000.0, 0.0)
    pressure[10, 25] = 2000.0  # runout at x = 50 m
    ds = synthetic_run(plane(SHAPE, 2.0, 30.0), release=release, max_depth=depth,
                       max_pressure=pressure, max_speed=np.sqrt(pressure / 2000.0))  # fmt: skip
    ds.attrs.update(released_volume=30.0, final_volume=28.5, outflow_volume=1.5, elapsed_time=42.0)
    return ds


def test_summary_numbers(run):
    lines = summary_lines(run)
    assert lines == [
        "rheology savage_hutter, basal friction coulomb (20 deg)",
        "42 s simulated",
        "released 30 m3, on the grid 28.5 m3, out of the grid 1.5 m3",
        "area reached 360 m2 (max_depth > 0.01 m)",
        "peak depth 1.5 m, peak speed 1.414 m/s, peak pressure 4 kPa",
    ]
    with_runout = summary_lines(run, runout(run, PATH))
    assert with_runout[-2:] == [
        "runout (max_pressure > 1000 Pa): s = 50.0 m at (2600050.0, 1200020.0) m",
        f"drop height {44.0 * math.tan(math.radians(30.0)):.1f} m over 44.0 m, "
        "runout angle 30.0 deg",
    ]


def test_figure_without_a_path(run):
    fig = report_figure(run)
    titles = [ax.get_title() for ax in fig.axes]
    assert all(f"{title} ({name})" in titles for name, (title, _) in REPORT_MAPS.items())
    summary = next(ax for ax in fig.axes if ax.texts)
    assert "released 30 m3" in summary.texts[0].get_text()
    assert fig.get_size_inches().tolist() == [11.69, 8.27]  # A4 landscape
    plt.close(fig)


def test_figure_with_a_path_marks_the_runout(run):
    point = runout(run, PATH)
    fig = report_figure(run, PATH)
    profile = next(ax for ax in fig.axes if ax.get_xlabel().startswith("distance along"))
    stars = [line for line in profile.lines if line.get_marker() == "*"]
    assert [line.get_xydata().tolist() for line in stars] == [[[point.s, point.elevation]]]
    angle_line = next(line for line in profile.lines if line.get_linestyle() == ":")
    (s0, z0), (s1, z1) = angle_line.get_xydata()
    assert math.degrees(math.atan2(z0 - z1, s1 - s0)) == pytest.approx(30.0, abs=1e-9)
    depth_map = next(ax for ax in fig.axes if ax.get_title() == "Peak depth (max_depth)")
    marked = [line.get_xydata().tolist() for line in depth_map.lines if line.get_marker() == "*"]
    assert marked == [[[X0 + 50.0, Y0 + 20.0]]]
    assert fig.get_size_inches().tolist() == [8.27, 11.69]  # A4 portrait
    plt.close(fig)


def test_no_runout_is_said_on_the_profile(run):
    fig = report_figure(run, PATH, threshold=1e5)
    profile = next(ax for ax in fig.axes if ax.get_xlabel().startswith("distance along"))
    assert profile.get_title().startswith("no node beside the path has max_pressure above 100000")
    plt.close(fig)


def test_report_files(run, tmp_path):
    open_before = plt.get_fignums()  # other tests' figures in this process
    png = write_report(run, tmp_path / "report.png")
    header = png.read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(header[16:20], "big"), int.from_bytes(header[20:24], "big")
    assert abs(width - 11.69 * 150) <= 1 and abs(height - 8.27 * 150) <= 1  # 150 dpi
    pdf = write_report(run, tmp_path / "sub" / "report.pdf", PATH)
    assert pdf.read_bytes()[:5] == b"%PDF-"
    with pytest.raises(ValueError, match="must be a .png or .pdf file"):
        write_report(run, tmp_path / "report.svg")
    assert plt.get_fignums() == open_before  # every figure of the reports closed
