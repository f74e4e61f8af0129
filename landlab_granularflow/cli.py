"""The ``granularflow`` command line.

``granularflow run CONFIG.toml`` runs a configuration (see
:mod:`landlab_granularflow.runner`), ``granularflow demo`` the bundled one.
Both show a progress bar on standard error, print a summary and write a
NetCDF file and PNG maps into ``--output``. The NetCDF file is written frame
by frame, with a checkpoint next to it: ``granularflow run CONFIG.toml
--resume`` continues a run that was killed, and ends with the file an
uninterrupted run writes. ``granularflow export RUN.nc`` writes the hazard
maps and the final deposit of a run as GeoTIFF (or ESRI ASCII) rasters for a
GIS, ``granularflow report RUN.nc`` a one-page figure (with ``--path``, the
profile along a path and the runout point). Bad input ends the command with
exit status 2 and one line saying what is wrong; a numerical breakdown with
exit status 1 and the solver's diagnostic (when, where, what), the frames
before it on disk.
"""

import argparse
import sys
from pathlib import Path

from . import runner
from .demo import DEMO_CONFIG
from .ensemble import add_ensemble_arguments
from .ensemble import ensemble_cli
from .solver import NumericalInstabilityError

#: Exit status for a run that broke down numerically.
FAILED = 1
#: Exit status for input the command cannot run (defined with the runner's errors).
BAD_INPUT = runner.BAD_INPUT

_RUN_HELP = """\
A run ends at its duration or, earlier, once a criterion of [run.stop]
holds (default: rest, or the kinetic energy below 1 percent of its peak);
--stop momentum=0.01 adds MoT-Voellmy's criterion, --stop
kinetic_energy=false drops the default one. The NetCDF file in the
output folder is written frame by frame and published at the start; every
60 s of wall time ([output] checkpoint_interval) and at the end it is
published with every frame so far, and a checkpoint (NAME.checkpoint.nc
for NAME.nc) is written next to it. If the run is interrupted (killed,
out of time), run the same command with --resume: the run continues from
the checkpoint, keeps the frames already written, and the final file
equals that of an uninterrupted run. --resume with a longer --duration
extends a finished run; without a checkpoint the run starts from the
beginning.
"""


class ProgressBar:
    """A one-line progress bar of simulated time, redrawn in place on a stream."""

    def __init__(self, stream=None, width=30):
        self._stream = sys.stderr if stream is None else stream
        self._width = width

    def __call__(self, elapsed, duration):
        done = min(elapsed / duration, 1.0)
        filled = round(done * self._width)
        bar = "#" * filled + "." * (self._width - filled)
        self._stream.write(f"\r[{bar}] {100 * done:5.1f} %  t = {elapsed:.1f} / {duration:g} s")
        if done >= 1.0:
            self._stream.write("\n")
        self._stream.flush()

    def close(self):
        """End the line (a run may stop early, at rest)."""
        self._stream.write("\n")
        self._stream.flush()


def _stop_override(text):
    """``CRITERION=VALUE`` of ``--stop`` as ``(criterion, value)``; the value as TOML reads it."""
    name, sign, value = text.partition("=")
    words = {"true": True, "false": False}
    if not sign or not name:
        raise argparse.ArgumentTypeError(f"expected CRITERION=VALUE, got {text!r}")
    if value.lower() in words:
        return name, words[value.lower()]
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{name}: expected true, false or a fraction, got {value!r}"
        ) from None


def _parser():
    parser = argparse.ArgumentParser(
        prog="granularflow", description="Granular avalanche and landslide runout on a DEM."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser(
        "run", help="run a TOML configuration (DEM, release, model)", epilog=_RUN_HELP
    )
    run.add_argument("config", type=Path, help="the configuration file (.toml)")
    run.add_argument(
        "--output", type=Path, default=None, help="output folder (default: next to CONFIG)"
    )
    run.add_argument(
        "--resume", action="store_true", help="continue an interrupted run in the output folder"
    )
    demo = commands.add_parser("demo", help="run the bundled release on a synthetic slope")
    demo.add_argument(
        "--output", type=Path, default=Path("granularflow-demo"), help="output folder"
    )
    for command in (run, demo):
        command.add_argument("--duration", type=float, help="simulated time, s (overrides)")
        command.add_argument(
            "--stop",
            action="append",
            default=[],
            metavar="CRITERION=VALUE",
            type=_stop_override,
            help="a stop criterion of [run.stop] (overrides; repeatable): rest=true|false, "
            "kinetic_energy=FRACTION|false, momentum=FRACTION|false",
        )
        command.add_argument("--quiet", action="store_true", help="no progress bar")
    ensemble = commands.add_parser("ensemble", help="run an ensemble of a configuration on Dask")
    add_ensemble_arguments(ensemble)
    export = commands.add_parser(
        "export", help="write the hazard maps and the deposit of a run as rasters for a GIS"
    )
    export.add_argument("run", type=Path, help="the run's NetCDF file")
    export.add_argument(
        "--format", choices=("geotiff", "asc"), default="geotiff", help="raster format"
    )
    export.add_argument(
        "--output", type=Path, default=None, help="output folder (default: next to RUN)"
    )
    report = commands.add_parser("report", help="draw a one-page report of a run (PNG or PDF)")
    report.add_argument("run", type=Path, help="the run's NetCDF file")
    report.add_argument("--path", type=Path, help="a path down the slope (GeoJSON or shapefile)")
    report.add_argument(
        "--output",
        type=Path,
        default=None,
        help="the figure, .png or .pdf (default: RUN-report.png)",
    )
    report.add_argument(
        "--variable", default="max_pressure", help="map of the runout (default: max_pressure)"
    )
    report.add_argument(
        "--threshold",
        type=float,
        help="runout threshold in the map's units (default: 1000 Pa, 0.1 m, 1 m/s)",
    )
    report.add_argument("--width", type=float, help="width of the path's domain, m (default: all)")
    return parser


def _export(args):
    from .io.export import export_maps

    folder = args.run.parent if args.output is None else args.output
    return export_maps(args.run, folder, fmt=args.format)


def _report(args):
    from .analysis import NoRunoutError
    from .analysis import read_path
    from .analysis import runout
    from .analysis import summary_lines
    from .analysis import write_report
    from .io.runfile import open_run

    ds = open_run(args.run)
    output = args.output or args.run.with_name(f"{args.run.stem}-report.png")
    path = None if args.path is None else read_path(args.path)
    options = {"variable": args.variable, "threshold": args.threshold, "width": args.width}
    written = write_report(ds, output, path, **options)
    lines = summary_lines(ds)
    if path is not None:
        try:
            lines = summary_lines(ds, runout(ds, path, **options))
        except NoRunoutError as error:
            lines.append(f"no runout: {error}")
    return [*lines, written]


def _post_process(args):
    """``export`` or ``report``: print what it made, one line each; returns the exit status."""
    command = _export if args.command == "export" else _report
    try:
        lines = command(args)
    except (ValueError, OSError, ImportError) as error:
        print(f"granularflow: error: {error}", file=sys.stderr)
        return BAD_INPUT
    for line in lines:
        print(f"wrote {line}" if isinstance(line, Path) else line)
    return 0


def main(argv=None):
    """Entry point of ``granularflow``; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "ensemble":
        return ensemble_cli(args)
    if args.command in ("export", "report"):
        return _post_process(args)
    config_path = DEMO_CONFIG if args.command == "demo" else args.config
    output = args.output
    if output is None:
        output = args.config.parent / f"{args.config.stem}-output"
    overrides = {} if args.duration is None else {"duration": args.duration}
    if args.stop:
        overrides["stop"] = dict(args.stop)
    progress = None if args.quiet else ProgressBar()
    resume = args.command == "run" and args.resume
    try:
        config = runner.load_config(config_path, **overrides)
        summary = runner.run(config, output, progress=progress, resume=resume)
    except (ValueError, OSError, NumericalInstabilityError) as error:
        if progress is not None:
            progress.close()
        print(f"granularflow: error: {error}", file=sys.stderr)
        if isinstance(error, NumericalInstabilityError):
            print(f"granularflow: the frames before it are in {output}", file=sys.stderr)
            return FAILED
        return BAD_INPUT
    if progress is not None and summary["simulated_time"] < config.duration:
        progress.close()
    for line in runner.format_summary(summary):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
