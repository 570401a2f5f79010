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
        with pytest.raises(WorkerTimedOut):
            pool.run(_hang, (3_600,), 0.5)
        # the one worker was stopped, not waited for: a worker still asleep would time this job out
        assert pool.run(_double, (3,), 60) == ("ok", 6)
        assert pool.run(_fail, (), 60) == ("raised", "ValueError: bad input")  # an exception keeps the worker
    finally:
        pool.close()


def _pid() -> int:
    return os.getpid()


def _allocate(n_bytes: int) -> int:
    return len(bytearray(n_bytes))


def test_a_worker_killed_while_idle_is_replaced_before_the_next_job() -> None:
    """Issue 32: kill an idle worker and every second /v1/apply answered 500 BrokenPipeError, forever."""
    pool = ProcessWorkers(1)
    try:
        kind, pid = pool.run(_pid, (), 60)
        os.kill(pid, signal.SIGKILL)
        time.sleep(0.2)
        for i in range(3):
            kind, new_pid = pool.run(_pid, (), 60)
            assert kind == "ok" and new_pid != pid, i
    finally:
        pool.close()


def test_a_workers_memory_is_capped() -> None:
    """Issue 32: a 200 MB array attribute took 13.9 GB in a service worker; the cap turns it into one job's
    MemoryError, and the worker lives on."""
    pool = ProcessWorkers(1, memory_bytes=512 * 1024**2)
    try:
        assert pool.run(_allocate, (64 * 1024**2,), 60) == ("ok", 64 * 1024**2)
        kind, text = pool.run(_allocate, (1024**3,), 60)
        assert (kind, text.split(":")[0]) == ("raised", "MemoryError")
        assert pool.run(_double, (5,), 60) == ("ok", 10)
    finally:
        pool.close()
