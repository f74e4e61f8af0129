"""The ``granularflow`` command line."""

import argparse
import sys

from .demo import run_demo


def main(argv=None):
    """Entry point of ``granularflow``; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="granularflow", description="Granular avalanche and landslide runout on a DEM."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="run the bundled release on a synthetic slope")
    demo.add_argument("--duration", type=float, default=60.0, help="simulated time, s")
    args = parser.parse_args(argv)
    if args.command == "demo":
        if not args.duration > 0.0:
            parser.error(f"--duration must be positive (got {args.duration})")
        run_demo(args.duration)
    return 0


if __name__ == "__main__":
    sys.exit(main())
