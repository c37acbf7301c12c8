"""One sweep on the worker thread: the request, the generator the `Task` drives, batch sizes."""

from __future__ import annotations

import math
import queue
from collections.abc import Generator
from dataclasses import dataclass
from typing import Any

from ...core.experiments import (
    Experiment,
    Progress,
    make_executor,
    run_experiment,
)

POLL_SECONDS = 0.2  # a sweep waiting on a slow batch still sees a cancel this often


@dataclass(frozen=True)
class SweepRequest:
    """Everything the worker thread needs to run one sweep."""

    experiment: Experiment
    executor: str
    workers: int
    skip: frozenset[tuple[Any, ...]] = frozenset()
    batch_size: int = 8
    max_pending: int | None = None


def sweep_steps(
    request: SweepRequest, inbox: queue.SimpleQueue[Progress]
) -> Generator[tuple[str, float], None, int]:
    """Run the sweep on the calling (worker) thread; each batch goes to ``inbox``.

    The executor is made here and always closed here, whether the sweep ends, fails or
    is cancelled (closing this generator closes `run_experiment`, which cancels the
    batches not started).
    """
    executor, close = make_executor(request.executor, request.workers)
    done = 0
    try:
        gen = run_experiment(
            request.experiment,
            executor,
            skip=set(request.skip),
            batch_size=request.batch_size,
            max_pending=request.max_pending,
            poll=POLL_SECONDS,
        )
        try:
            for prog in gen:
                if prog.rows:  # a row-less progress is only a chance to see a cancel
                    inbox.put(prog)
                done = prog.done
                yield ("rows", prog.done / max(prog.total, 1))
        finally:
            gen.close()
    finally:
        close()
    return done


def batch_plan(spec: str, todo: int, workers: int) -> tuple[int, int | None]:
    """(rows per task, tasks in flight): small batches for live rows and a quick cancel."""
    if spec == "inline":
        return 1, 1  # the inline executor runs at submit: one row per yield
    per_worker = 8  # several batches per worker keep them all busy to the end
    size = max(1, min(8, math.ceil(todo / max(workers * per_worker, 1))))
    return size, None
