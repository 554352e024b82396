"""Where evaluations run: any ``concurrent.futures.Executor`` (the optimizer never owns evaluation).

Local processes by default; a Dask distributed cluster when given a scheduler address (its
``Client.get_executor()`` is a standard executor); in-process for one worker, which keeps tests
and profiling simple.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor

from gaitsim.errors import ConfigError


class InlineExecutor(Executor):
    """Runs each call immediately in this process (``workers=1``)."""

    def submit(self, fn: Callable, /, *args, **kwargs) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # the caller sees it through the future, as with a pool
            fut.set_exception(exc)
        return fut


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


@contextlib.contextmanager
def make_executor(*, workers: int | None = None, scheduler: str | None = None) -> Iterator[Executor]:
    """An executor for ``workers`` local processes, or for the Dask cluster at ``scheduler``."""
    if scheduler:
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - dask[distributed] is a dependency
            raise ConfigError("--scheduler needs dask[distributed] installed") from None
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ConfigError(f"cannot connect to the Dask scheduler at {scheduler} ({exc})") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    n = default_workers() if not workers else int(workers)
    if n < 1:
        raise ConfigError(f"--workers must be >= 1, got {n}")
    if n == 1:
        yield InlineExecutor()
        return
    with ProcessPoolExecutor(max_workers=n) as pool:
        yield pool
