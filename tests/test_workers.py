"""Worker processes: a crash or a hang costs one job; the pool keeps its size and keeps working."""

from __future__ import annotations

import os
import signal
import time

import pytest

from usd_text2mat.app.workers import ProcessWorkers, WorkerCrashed, WorkerTimedOut


def _double(x: int) -> int:
    return 2 * x


def _crash() -> None:
    os.kill(os.getpid(), signal.SIGSEGV)  # what USD's parser does on a 100,000-deep file


def _hang(seconds: float) -> None:
    time.sleep(seconds)


def _fail() -> None:
    raise ValueError("bad input")


def test_a_crash_and_a_hang_cost_one_job_each() -> None:
    pool = ProcessWorkers(1)
    try:
        assert pool.run(_double, (21,), 60) == ("ok", 42)
        with pytest.raises(WorkerCrashed) as crashed:
            pool.run(_crash, (), 60)
        assert crashed.value.exitcode == -signal.SIGSEGV
        assert pool.run(_double, (2,), 60) == ("ok", 4)  # a fresh worker took its place
        t = time.perf_counter()
        with pytest.raises(WorkerTimedOut):
            pool.run(_hang, (60,), 0.5)
        assert time.perf_counter() - t < 10  # stopped, not waited for
        assert pool.run(_double, (3,), 60) == ("ok", 6)
        assert pool.run(_fail, (), 60) == ("raised", "ValueError: bad input")  # an exception keeps the worker
    finally:
        pool.close()
