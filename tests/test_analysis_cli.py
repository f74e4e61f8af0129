"""``granularflow export`` and ``granularflow report``: the files, the summary, clear errors."""

import json

import numpy as np
import pytest
import rioxarray

from landlab_granularflow import cli
from landlab_granularflow.io import write_run
from landlab_granularflow.io.runfile import RUN_MAPS

from .synthetic_runs import ORIGIN
from .synthetic_runs import plane
from .synthetic_runs import synthetic_run

SHAPE = (11, 21)
X0, Y0 = ORIGIN


@pytest.fixture
def run_file(tmp_path):
    release = np.zeros(SHAPE, dtype=bool)
    release[4:7, 1:3] = True  # x = 2..4 m
    depth = np.zeros(SHAPE)
    depth[4:7, 1:15] = 0.8  # to x = 28 m
    ds = synthetic_run(plane(SHAPE, 2.0, 35.0), release=release, max_depth=depth,
                       max_pressure=2000.0 * depth, final_depth=depth / 2.0)  # fmt: skip
    return write_run(ds, tmp_path / "slide.nc")


def line_file(folder, coordinates, crs="urn:ogc:def:crs:EPSG::2056"):
    path = folder / "path.geojson"
    path.write_text(json.dumps({
        "type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": crs}},
        "features": [{"type": "Feature", "properties": {},
                      "geometry": {"type": "LineString", "coordinates": coordinates}}],
    }))  # fmt: skip
    return path


def test_export_writes_one_geotiff_per_map(run_file, tmp_path, capsys):
    assert cli.main(["export", str(run_file)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [f"wrote {tmp_path / f'slide_{name}.tif'}" for name in RUN_MAPS]
    with rioxarray.open_rasterio(tmp_path / "slide_final_depth.tif") as raster:
        assert float(raster.max()) == 0.4 and raster.rio.crs.to_epsg() == 2056
    grids = tmp_path / "grids"
    assert cli.main(["export", str(run_file), "--format", "asc", "--output", str(grids)]) == 0
    assert sorted(p.name for p in grids.glob("*.asc")) == sorted(
        f"slide_{name}.asc" for name in RUN_MAPS
    )


def test_report_with_a_path(run_file, tmp_path, capsys):
    path = line_file(tmp_path, [[X0, Y0 + 10.0], [X0 + 40.0, Y0 + 10.0]])
    output = tmp_path / "figures" / "slide.pdf"
    assert cli.main(["report", str(run_file), "--path", str(path), "--output", str(output)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "runout (max_pressure > 1000 Pa): s = 28.0 m at (2600028.0, 1200008.0) m" in out
    assert out[-2].endswith("runout angle 35.0 deg") and out[-1] == f"wrote {output}"
    assert output.read_bytes()[:5] == b"%PDF-"
    assert cli.main(["report", str(run_file), "--path", str(path), "--threshold", "1e9"]) == 0
    out = capsys.readouterr().out
    assert "no runout: no node beside the path has max_pressure above 1e+09 Pa" in out
    assert (tmp_path / "slide-report.png").is_file()


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["export", "{folder}/notes.nc"], "notes.nc' is not the NetCDF file of a run"),
        (["report", "{folder}/missing.nc"], "run file not found"),
        (["report", "{run}", "--path", "{folder}/far.geojson"], "the path leaves the grid"),
        (["report", "{run}", "--path", "{folder}/lv03.geojson"], "the path leaves the grid"),
        (["report", "{run}", "--output", "{folder}/slide.svg"], "must be a .png or .pdf"),
        (["report", "{run}", "--path", "{folder}/path.geojson", "--variable", "depth"],
         "variable must be one of"),
    ],
)  # fmt: skip
def test_errors_are_one_line(run_file, tmp_path, capsys, arguments, message):
    (tmp_path / "notes.nc").write_text("notes")
    line_file(tmp_path, [[X0, Y0], [X0 + 400.0, Y0]]).rename(tmp_path / "far.geojson")
    lv03 = line_file(tmp_path, [[X0, Y0], [X0 + 4.0, Y0]], crs="urn:ogc:def:crs:EPSG::21781")
    lv03.rename(tmp_path / "lv03.geojson")
    line_file(tmp_path, [[X0, Y0], [X0 + 4.0, Y0]])
    argv = [a.format(folder=tmp_path, run=run_file) for a in arguments]
    assert cli.main(argv) == cli.BAD_INPUT
    err = capsys.readouterr().err
    assert err.startswith("granularflow: error:") and message in err, err
    assert err.count("\n") == 1
