"""Results of a function over tasks, as they finish, from worker processes (spawned: torch and OpenMP do
not survive a fork) or, with workers=0, in this process (tests, debugging)."""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Iterable, Iterator
from typing import Any


def results(fn: Callable, tasks: Iterable, workers: int, init: Callable[..., None], initargs: tuple) -> Iterator[Any]:
    if workers == 0:
        import torch

        threads = torch.get_num_threads()  # the workers' init sets their own; the caller's is given back
        try:
            init(*initargs)
            yield from map(fn, tasks)
        finally:
            torch.set_num_threads(threads)
        return
    with mp.get_context("spawn").Pool(workers, initializer=init, initargs=initargs) as pool:
        yield from pool.imap_unordered(fn, tasks)
