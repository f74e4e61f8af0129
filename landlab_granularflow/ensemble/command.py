"""The ``granularflow ensemble`` command: its arguments, progress bar, run and summary."""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from .. import runner
from .config import load_ensemble
from .dataset import write_ensemble
from .execution import import_distributed
from .execution import run_ensemble
from .execution import run_serial
from .figures import save_exceedance_maps
from .statistics import add_statistics
from .statistics import runout_distribution
from .statistics import succeeded


class MemberProgress:
    """A one-line progress bar of the completed members, redrawn in place on a stream.

    Call it as ``progress(completed, total, failed)``; it ends the line at the
    last member.
    """

    def __init__(self, stream=None, width=30):
        self.stream = stream or sys.stderr
        self.width = width

    def __call__(self, completed, total, failed=0):
        bar = ("#" * round(self.width * completed / total)).ljust(self.width, ".")
        print(
            f"\r[{bar}] {completed}/{total} members ({failed} failed)",
            end="\n" if completed >= total else "",
            file=self.stream,
            flush=True,
        )


def add_ensemble_arguments(parser):
    """Add the arguments of ``granularflow ensemble`` to an argparse parser."""
    parser.add_argument("config", type=Path, help="run configuration with an [ensemble] table")
    parser.add_argument(
        "--output", type=Path, default=None, help="output folder (default: next to CONFIG)"
    )
    parser.add_argument("--members", type=int, help="number of sampled members (overrides)")
    parser.add_argument("--seed", type=int, help="seed of the sampling (overrides)")
    parser.add_argument(
        "--workers", type=int, help="LocalCluster workers, 0: in this process (overrides)"
    )
    parser.add_argument("--scheduler", help="address of a running Dask scheduler to use instead")
    parser.add_argument("--duration", type=float, help="simulated time, s (overrides)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def ensemble_cli(args):
    """Run ``granularflow ensemble`` with parsed arguments; returns the exit status.

    0 when at least one member succeeded (failures are listed), 1 when all
    failed, :data:`landlab_granularflow.runner.BAD_INPUT` (2) for input that
    cannot run, with one line ``granularflow: error: ...``.
    """
    overrides = {} if args.duration is None else {"duration": args.duration}
    progress = None if args.quiet else MemberProgress()
    output = args.output or args.config.parent / f"{args.config.stem}-ensemble"
    start = time.perf_counter()
    try:
        settings = load_ensemble(
            args.config, size=args.members, seed=args.seed, workers=args.workers, **overrides
        )
        ensemble = settings.ensemble
        where = _where(args.scheduler, settings.workers)
        print(f"ensemble: {len(ensemble)} members of {args.config.name} {where}")
        if args.scheduler is not None:
            distributed = import_distributed()
            with distributed.Client(args.scheduler) as client:
                ds = run_ensemble(ensemble, client=client, progress=progress)
        elif settings.workers == 0:
            ds = run_serial(ensemble, progress=progress, numba_threads=1)
        else:
            ds = run_ensemble(ensemble, n_workers=settings.workers, progress=progress)
        ds = add_statistics(ds, **settings.statistics)
        output.mkdir(parents=True, exist_ok=True)
        files = [Path(write_ensemble(ds, output / settings.netcdf))]
        if settings.maps and int(succeeded(ds).sum()):
            files += save_exceedance_maps(ds, output)
    except (ValueError, OSError, ImportError) as error:
        print(f"granularflow: error: {error}", file=sys.stderr)
        return runner.BAD_INPUT
    for line in format_ensemble_summary(ds, time.perf_counter() - start):
        print(line)
    for path in files:
        print(f"wrote {path}")
    return 0 if succeeded(ds).any() else 1


def _where(scheduler, workers):
    if scheduler is not None:
        return f"on the Dask scheduler {scheduler}"
    if workers == 0:
        return "in this process"
    return f"on {workers} worker{'s' if workers > 1 else ''}"


def format_ensemble_summary(ds, wall_time=None):
    """The summary of an ensemble dataset as lines of text.

    Examples
    --------
    >>> import xarray as xr
    >>> ds = xr.Dataset({"runout_length": ("member", [200.0, 220.0, np.nan]),
    ...                  "failed": ("member", [False, False, True]),
    ...                  "error": ("member", ["", "", "ValueError: bad"])},
    ...                 coords={"member": [0, 1, 2], "voellmy_xi": ("member", [1.0, 2.0, -3.0])})
    >>> print("\\n".join(format_ensemble_summary(ds)))
    3 members: 2 run, 1 failed
    runout length, m: min 200.0, 5% 201.0, 50% 210.0, 95% 219.0, max 220.0
    failed: member 2 (voellmy_xi=-3): ValueError: bad
    """
    ok = succeeded(ds)
    n = ds.sizes["member"]
    line = f"{n} members: {int(ok.sum())} run, {n - int(ok.sum())} failed"
    if wall_time is not None:
        line += f", {wall_time:.1f} s wall time ({n / wall_time * 60.0:.1f} members/min)"
    lines = [line]
    if ok.any():
        runout = runout_distribution(ds, (0.05, 0.5, 0.95))
        quantiles = ", ".join(
            f"{100 * q:g}% {v:.1f}"
            for q, v in zip(runout.quantiles["runout_quantile"].values, runout.quantiles.values,
                            strict=True)
        )  # fmt: skip
        lines.append(
            f"runout length, m: min {float(runout.values.min()):.1f}, {quantiles}, "
            f"max {float(runout.values.max()):.1f}"
        )
    names = [n for n, c in ds.coords.items() if c.dims == ("member",) and n != "member"]
    for index in np.flatnonzero(~ok):
        member = ds.isel(member=int(index))
        values = ", ".join(f"{n}={_short(member[n].values.item())}" for n in names)
        lines.append(f"failed: member {int(member['member'])} ({values}): {member['error'].item()}")
    return lines


def _short(value):
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def main_ensemble(argv=None):
    """Entry point of ``python -m landlab_granularflow.ensemble``; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="granularflow ensemble",
        description="Run an ensemble of a runout configuration on Dask.",
    )
    return ensemble_cli(add_ensemble_arguments(parser).parse_args(argv))
