"""Members per minute of an ensemble of the demo terrain, on 1 and 2 Dask workers.

The ensemble: the bundled demo (``granularflow demo``: a 2 m lens on a 32 degree
slope bending into a flat, 61 x 176 nodes of 2 m, run until at rest, about 22 s
simulated) with an uncertain basal friction angle (normal, 22 +- 1.5 degrees,
truncated to 18..26) and release thickness (factor uniform in 0.7..1.3), seed 2026.

For each worker count the script starts a ``LocalCluster`` (one thread and one
numba thread per worker process; its start-up is timed apart), loads the numba
kernels in every worker with one short run, then times ``run_ensemble`` end to end
(submission, the members, gathering the maps, building the dataset). The baseline is
the same members run one after the other in this process (``run_serial``) with one
numba thread, measured in the same process: compare the ratios on a shared machine.

    python benchmarks/ensemble.py                      # 16 members, 1 and 2 workers
    python benchmarks/ensemble.py --members 32 --workers 1 2 4
"""

import argparse
import os
import time

from landlab_granularflow import ensemble as ens
from landlab_granularflow import runner
from landlab_granularflow.demo import DEMO_CONFIG


def demo_ensemble(size, duration=None):
    overrides = {} if duration is None else {"duration": duration}
    return ens.Ensemble(
        runner.load_config(DEMO_CONFIG, **overrides),
        {
            "basal_friction_angle": ens.Normal(22.0, 1.5, low=18.0, high=26.0),
            "release_thickness_factor": ens.Uniform(0.7, 1.3),
        },
        size=size,
        seed=2026,
    )


def warm_up():
    """One short member: loads the cached numba kernels of this process."""
    member = demo_ensemble(1, duration=1.0).members[0]
    return "error" not in ens.run_member(member, maps=("max_depth",))


def per_minute(count, seconds):
    return count / seconds * 60.0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--members", type=int, default=16, help="members per measurement")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts")
    parser.add_argument("--duration", type=float, help="simulated time, s (default: the demo's)")
    args = parser.parse_args(argv)

    import distributed

    ensemble = demo_ensemble(args.members, args.duration)
    print(f"{len(ensemble)} members of the demo terrain, os.cpu_count() = {os.cpu_count()}")

    warm_up()
    start = time.perf_counter()
    serial = ens.run_serial(ensemble, numba_threads=1)
    baseline = per_minute(len(ensemble), time.perf_counter() - start)
    steps = int(serial["steps"].sum())
    print(f"serial, this process, 1 numba thread: {baseline:7.1f} members/min "
          f"({steps / len(ensemble):.0f} steps per member)")  # fmt: skip

    print(f"{'workers':>7}  {'start, s':>8}  {'members/min':>11}  {'/ serial':>8}  {'bitwise':>7}")
    for n_workers in args.workers:
        start = time.perf_counter()
        with ens.local_cluster(n_workers) as cluster, distributed.Client(cluster) as client:
            client.run(warm_up)
            started = time.perf_counter() - start
            start = time.perf_counter()
            ds = ens.run_ensemble(ensemble, client=client)
            rate = per_minute(len(ensemble), time.perf_counter() - start)
        same = all(ds[name].equals(serial[name]) for name in ens.MEMBER_MAPS)
        print(f"{n_workers:>7}  {started:>8.1f}  {rate:>11.1f}  {rate / baseline:>8.2f}  "
              f"{str(same):>7}")  # fmt: skip


if __name__ == "__main__":
    main()
