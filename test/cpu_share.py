"""The CPU threads each test process may use: the machine's cores shared among pytest-xdist's workers.

Two workers on two cores that each run torch on two threads oversubscribe the cores, and torch's
intra-op threads then wait on one another far longer than the work takes (a benchmark test took 29 s
alone and 177 s beside another worker). So each worker, and every node process it starts (they
inherit OMP_NUM_THREADS), uses its share.
"""

from __future__ import annotations

import os


def cpu_threads() -> int:
    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    return max(1, (os.cpu_count() or 1) // max(workers, 1))
