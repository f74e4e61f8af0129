"""A real run, timed in parts: the solver's wet-cell updates per second and the output's share.

Usage::

    python benchmarks/real_path.py CONFIG.toml [CONFIG.toml ...] [--threads 1]
                                   [--stop momentum=0.01 ...] [--size 1000]

Each ``CONFIG.toml`` is a run file of ``granularflow run`` on a real DEM
(for instance those that the avalanche-path comparison writes, with their
Voellmy friction and 5 s frames). With ``--threads`` numba threads, for
each file the script

1. compiles (or loads from the numba cache) every kernel the run needs, and
   imports what writing a file needs, with a run of one simulated second
   into a temporary folder, not timed;
2. times the *solver*: the run built from the file, advanced through its
   output times by :func:`landlab_granularflow.driver.advance` with its
   stop criteria (``--stop`` overrides them, as on the command line),
   nothing recorded;
3. runs the same again, untimed, counting after every internal step the
   wet nodes (depth > 0): the run is deterministic, so it takes the same
   steps, and ``sum of wet nodes over the steps / solver time`` is the
   solver's rate in wet-cell updates per second;
4. times the *whole run*, :func:`landlab_granularflow.runner.run` into a
   temporary folder (reading the inputs; the frames, the checkpoints and
   the final file, as ``granularflow run`` writes them), and the reading
   of the inputs alone (:func:`~landlab_granularflow.runner.build_run`):
   the output's share of the run's wall time is what is left of it once
   the solver and the reading are taken off;

and repeats steps 2 (without the count) and 4 ``--repeats`` times,
alternately, keeping the fastest of each (the machines are shared). Then
it times the fully wet case of ``throughput.py`` (``--size`` squared
nodes, ``--steps`` steps, the fastest of ``--repeats``) on the same
threads, and reports each path's rate as a ratio to it: the fraction of
the fully wet rate that a step keeps on the path's few, scattered wet
cells. A cell-update is one node advanced by one full step, as in
``throughput.py``.
"""

import argparse
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numba
import numpy as np

from landlab_granularflow import runner
from landlab_granularflow.cli import _stop_override
from landlab_granularflow.driver import advance
from landlab_granularflow.driver import output_times
from landlab_granularflow.stopping import DURATION
from landlab_granularflow.stopping import StopCriteria

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from throughput import build_case  # noqa: E402  (the fully wet case, next to this file)
from throughput import measure  # noqa: E402

WARM_UP = 1.0  # s simulated by the untimed run that compiles the kernels


def solver_run(config, count_wet=False):
    """Build the run and advance it without output: (flow, wall time, wet-cell updates)."""
    _, flow, _ = runner.build_run(config)
    times = output_times(config.duration, config.output_interval)
    if not count_wet:
        start = time.perf_counter()
        advance(flow, times, stop=config.stop)
        return flow, time.perf_counter() - start, None
    # The hazard maps are folded in after every internal step, from the
    # solver's own state (the fields are synced at the end of a call only):
    # count the wet nodes there.
    peaks, wet = flow._peaks, [0]
    update = peaks.update

    def counting_update(time, solver):
        update(time, solver)
        wet[0] += int(np.count_nonzero(solver.thickness > 0.0))

    peaks.update = counting_update
    advance(flow, times, stop=config.stop)
    return flow, None, wet[0]


def measure_path(path, threads, stop, repeats):
    config = runner.load_config(path)
    if stop:
        config = replace(config, stop=StopCriteria.from_table({**config.stop.as_table(), **stop}))
    with tempfile.TemporaryDirectory() as folder:  # compiles and imports, not timed
        runner.run(replace(config, duration=WARM_UP), folder)
    counted, _, wet_updates = solver_run(config, count_wet=True)
    builds, solvers, runs = [], [], []
    for _ in range(repeats):  # alternately, the fastest of each
        start = time.perf_counter()
        runner.build_run(config)
        builds.append(time.perf_counter() - start)
        flow, wall, _ = solver_run(config)
        solvers.append(wall)
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            summary = runner.run(config, folder)
            runs.append(time.perf_counter() - start)
            written = sum(f.stat().st_size for f in Path(folder).iterdir()) / 1e6
        if (counted.substeps, counted.elapsed_time) != (flow.substeps, flow.elapsed_time):
            raise RuntimeError("the counting run took other steps than the timed one")
    build_wall, solver_wall, run_wall = min(builds), min(solvers), min(runs)
    return {
        "path": Path(path).parent.name or str(path),
        "threads": threads,
        "stop": config.stop.describe(),
        "end": summary["end_reason"],
        "end_time": summary["simulated_time"],
        "steps": flow.substeps,
        "mean_wet": wet_updates / flow.substeps,
        "solver_s": solver_wall,
        "rate": wet_updates / solver_wall,
        "run_s": run_wall,
        "build_s": build_wall,
        "output_share": (run_wall - build_wall - solver_wall) / run_wall,
        "written_mb": written,
        "same_end": summary["simulated_time"] == flow.elapsed_time,
    }


def fully_wet_rate(size, steps, repeats):
    grid, flow = build_case(size)
    flow.run_one_step(flow.calc_time_step())  # compiles, not timed

    class NoBaseline:
        def rate(self, steps):
            return 1.0

    best, median, _, _, _ = measure(flow, NoBaseline(), grid.number_of_nodes, steps, repeats)
    return best, median


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="+", type=Path, help="run files (.toml)")
    parser.add_argument("--threads", type=int, default=1, help="numba threads (default 1)")
    parser.add_argument("--stop", action="append", default=[], type=_stop_override,
                        metavar="CRITERION=VALUE", help="override a stop criterion")
    parser.add_argument("--size", type=int, default=1000, help="fully wet case, nodes a side")
    parser.add_argument("--steps", type=int, default=10, help="fully wet case, steps a repeat")
    parser.add_argument("--repeats", type=int, default=3,
                        help="repeats of each timing, the fastest kept")
    args = parser.parse_args(argv)
    numba.set_num_threads(args.threads)
    results = [measure_path(path, args.threads, dict(args.stop), args.repeats)
               for path in args.configs]
    best, median = fully_wet_rate(args.size, args.steps, args.repeats)
    print(f"numba threads {args.threads}; fully wet {args.size}^2: fastest "
          f"{best / 1e6:.2f} M cell-updates/s, median {median / 1e6:.2f}")
    header = ("path", "end (s)", "by", "steps", "wet/step", "solver (s)", "M wet/s",
              "ratio", "run (s)", "inputs (s)", "output")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in results:
        ended = r["end"] if r["end"] != DURATION else "duration"
        print(f"| {r['path']} | {r['end_time']:.1f} | {ended} | {r['steps']} | "
              f"{r['mean_wet']:.0f} | {r['solver_s']:.2f} | {r['rate'] / 1e6:.2f} | "
              f"{r['rate'] / best:.2f} | {r['run_s']:.2f} | {r['build_s']:.2f} | "
              f"{100 * r['output_share']:.0f} % |")
        if not r["same_end"]:
            print(f"  {r['path']}: the run ended elsewhere than the solver alone")
    print(f"stop criteria: {results[0]['stop']}; output: {results[0]['written_mb']:.0f} MB "
          "written by the first run")
    return 0


if __name__ == "__main__":
    sys.exit(main())
