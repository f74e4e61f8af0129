"""Settings of a test session, applied before any test module imports numba.

Under pytest-xdist (``pytest -n auto``, the README's test command) each
worker is a process of its own, and numba's OpenMP threads wait for work by
spinning: two workers with a thread per core each put twice as many busy
threads as there are cores on the machine, and a run slowed down severalfold
on a shared two-core machine. Each worker therefore gets its share of the
cores as numba threads (its notebook kernels and subprocesses inherit it).
A serial run keeps numba's default, a thread per core.
"""

import os

_WORKERS = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
if _WORKERS > 1:
    os.environ.setdefault("NUMBA_NUM_THREADS", str(max(1, (os.cpu_count() or 1) // _WORKERS)))
