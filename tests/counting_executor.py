"""An in-process executor that counts what is submitted to it: how tests see which runs evaluated anything."""

from __future__ import annotations

from gaitsim.optimize.executors import InlineExecutor


class CountingExecutor(InlineExecutor):
    """:class:`InlineExecutor` that counts its ``submit`` calls (one per evaluated candidate)."""

    def __init__(self) -> None:
        self.calls = 0

    def submit(self, fn, /, *args, **kwargs):
        self.calls += 1
        return super().submit(fn, *args, **kwargs)
