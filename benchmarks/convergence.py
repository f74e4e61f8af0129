"""Grid convergence on a real DEM: the same run at several cell sizes.

Usage::

    python benchmarks/convergence.py CONFIG.toml [CONFIG.toml ...]
                                     [--spacings 10 5 2.5] [--threads 2]

Each ``CONFIG.toml`` is a run file of ``granularflow run`` whose DEM is an
ESRI ASCII grid (for instance those of the avalanche-path comparison). For
each spacing the script resamples the DEM onto a grid of that spacing with
the same lower-left node and extent (bilinear interpolation of the DEM with
its NoData cells filled as :func:`~landlab_granularflow.read_dem` fills them;
NoData where the nearest original cell is NoData), writes it next to a copy
of the run file, and runs it with :func:`landlab_granularflow.runner.run`
(the same release polygon, model and stop criteria). It then reports, for
each spacing:

- the end of the run (its ``end_reason`` and ``end_time``: with the default
  criteria, the time at which the kinetic energy fell below 1 % of its
  peak);
- the runout length of the summary (from the highest released node to the
  farthest node of the deposit deeper than 5 cm);
- the 95th percentile of the peak speed over the footprint (the nodes whose
  peak depth exceeds ``--footprint`` m, 0.1 by default);
- the footprint's intersection over union with that of the next finer
  spacing, both taken on the finer grid (the coarser map read at its nearest
  node).

A spacing within 1 % of the DEM's own runs the DEM file itself.
"""

import argparse
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numba
import numpy as np
from landlab import RasterModelGrid
from landlab.io import esri_ascii
from scipy.interpolate import RegularGridInterpolator

from landlab_granularflow import read_dem
from landlab_granularflow import read_run
from landlab_granularflow import runner

NODATA = -9999.0


def ascii_nodata(path):
    """NoData mask of an ESRI ASCII grid, south row first, and its NoData value."""
    header = {}
    with open(path) as stream:
        for _ in range(6):
            key, value = stream.readline().split()
            header[key.lower()] = float(value)
        values = np.loadtxt(stream)
    nodata = header.get("nodata_value", NODATA)
    return values[::-1] == nodata


def resampled_dem(path, spacing, folder):
    """The DEM at ``path`` resampled to ``spacing`` (m), written to ``folder``; its path."""
    grid = read_dem(path)
    if abs(spacing - grid.dx) <= 0.01 * grid.dx:
        return Path(path)
    n_rows, n_cols = grid.shape
    x0, y0 = grid.xy_of_lower_left
    x = x0 + grid.dx * np.arange(n_cols)
    y = y0 + grid.dy * np.arange(n_rows)
    elevation = grid.at_node["topographic__elevation"].reshape(grid.shape)
    nodata = ascii_nodata(path)
    shape = (int((y[-1] - y0) // spacing) + 1, int((x[-1] - x0) // spacing) + 1)
    fine = RasterModelGrid(shape, xy_spacing=spacing, xy_of_lower_left=(x0, y0))
    points = np.column_stack([fine.y_of_node, fine.x_of_node])
    values = RegularGridInterpolator((y, x), elevation)(points)
    nearest = RegularGridInterpolator((y, x), nodata.astype(float), method="nearest")(points)
    values[nearest > 0.5] = NODATA
    fine.add_field("topographic__elevation", values, at="node")
    target = Path(folder) / f"dem_{spacing:g}m.asc"
    target.write_text(esri_ascii.dump(fine, name="topographic__elevation", nodata_value=NODATA))
    return target


def run_at(config, spacing, folder, footprint):
    dem = resampled_dem(config.dem["path"], spacing, folder)
    out = Path(folder) / f"out_{spacing:g}m"
    summary = runner.run(replace(config, dem={**config.dem, "path": dem}, maps=False), out)
    ds = read_run(out / config.netcdf)
    wet = ds["max_depth"].values > footprint
    return {
        "spacing": spacing,
        "nodes": int(ds.sizes["x"] * ds.sizes["y"]),
        "end": summary["end_reason"],
        "end_time": summary["simulated_time"],
        "runout": summary["runout_length"],
        "p95_speed": float(np.percentile(ds["max_speed"].values[wet], 95.0)),
        "footprint": wet,
        "x": ds["x"].values,
        "y": ds["y"].values,
        "steps": summary["steps"],
        "wall": summary["wall_time"],
    }


def iou(coarse, fine):
    """Intersection over union of two footprints, on the finer one's grid."""
    nearest_x = np.clip(np.rint((fine["x"] - coarse["x"][0]) / coarse["spacing"]).astype(int),
                        0, coarse["x"].size - 1)  # fmt: skip
    nearest_y = np.clip(np.rint((fine["y"] - coarse["y"][0]) / coarse["spacing"]).astype(int),
                        0, coarse["y"].size - 1)  # fmt: skip
    seen = coarse["footprint"][np.ix_(nearest_y, nearest_x)]
    both = np.count_nonzero(seen & fine["footprint"])
    either = np.count_nonzero(seen | fine["footprint"])
    return both / either if either else float("nan")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="+", type=Path, help="run files (.toml)")
    parser.add_argument("--spacings", nargs="+", type=float, default=[10.0, 5.0, 2.5],
                        help="cell sizes, m, coarsest first")  # fmt: skip
    parser.add_argument("--threads", type=int, default=2, help="numba threads")
    parser.add_argument("--footprint", type=float, default=0.1, help="peak depth, m")
    args = parser.parse_args(argv)
    numba.set_num_threads(args.threads)
    header = ("path", "dx (m)", "nodes", "end (s)", "by", "steps", "runout (m)",
              "p95 peak speed (m/s)", "IoU with the next finer", "wall (s)")  # fmt: skip
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for path in args.configs:
        config = runner.load_config(path)
        with tempfile.TemporaryDirectory() as folder:
            runs = [run_at(config, spacing, folder, args.footprint) for spacing in args.spacings]
        for coarse, fine in zip(runs, [*runs[1:], None], strict=True):
            overlap = "" if fine is None else f"{iou(coarse, fine):.3f}"
            print(f"| {path.parent.name} | {coarse['spacing']:g} | {coarse['nodes']} | "
                  f"{coarse['end_time']:.1f} | {coarse['end']} | {coarse['steps']} | "
                  f"{coarse['runout']:.1f} | {coarse['p95_speed']:.1f} | {overlap} | "
                  f"{coarse['wall']:.1f} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
