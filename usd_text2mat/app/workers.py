"""Jobs in worker processes the service can kill: a USD parser crash or a hang costs one request, not the service.

A worker is a long-lived child process (``spawn``: nothing of the server's threads or sockets is inherited) that
runs one job at a time - a top-level function and its arguments, both pickled - and sends back what the function
returns. A new worker first loads what jobs need (``warm``); that time is not counted against a job's limit.
When the child dies (a segfault in USD's parser on a 100,000-deep file, the kernel's OOM killer) the caller gets
:class:`WorkerCrashed`; when the job outlives its time limit the child is killed and the caller gets
:class:`WorkerTimedOut`. Either way a fresh child takes its place, so the pool keeps its size; a child found dead
while idle (killed from outside) is replaced before it is given a job. Each child's data memory is capped
(``RLIMIT_DATA``, :data:`WORKER_MEMORY_BYTES` by default), so one huge array costs its request, not the machine:
Python's allocations past it raise ``MemoryError`` (the job's "raised" answer), USD's end the child.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import queue
import resource
import threading
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from typing import Any

__all__ = ["WORKER_MEMORY_BYTES", "ProcessWorkers", "WorkerCrashed", "WorkerTimedOut"]


#: Seconds a new worker may take to start and load (imports, the predictor) before its first job.
WARM_TIMEOUT_S = 300.0
#: Data memory (heap and private mappings) one worker process may hold: 2 GiB.
WORKER_MEMORY_BYTES = 2 * 1024**3


class WorkerCrashed(RuntimeError):
    """The worker process died while running the job (``exitcode``: negative for a signal)."""

    def __init__(self, exitcode: int | None) -> None:
        self.exitcode = exitcode
        how = f"signal {-exitcode}" if exitcode is not None and exitcode < 0 else f"exit code {exitcode}"
        super().__init__(f"the worker process died ({how})")


class WorkerTimedOut(RuntimeError):
    """The job ran past its time limit; its worker process was killed."""


def _serve(
    conn: Connection, warm: Callable[..., Any] | None, warm_args: Sequence[Any], memory_bytes: int | None
) -> None:
    """The child's process: its memory capped, then :func:`_loop`, ended quietly by Ctrl-C (a terminal sends SIGINT
    to the service and its workers alike; the service stops them itself)."""
    if memory_bytes is not None:  # this process is ours alone: a worker we started to be killed when it fails
        resource.setrlimit(resource.RLIMIT_DATA, (memory_bytes, memory_bytes))
    with contextlib.suppress(KeyboardInterrupt):
        _loop(conn, warm, warm_args)


def _loop(conn: Connection, warm: Callable[..., Any] | None, warm_args: Sequence[Any]) -> None:
    """The child's loop: run each (function, arguments) received, send back ("ok", result) or ("raised", text)."""
    if warm is not None:
        try:
            warm(*warm_args)
        except Exception:  # noqa: BLE001 - a failed warm-up only costs the first job its load time
            pass
    conn.send(("ready", None))
    while True:
        try:
            fn, args = conn.recv()
        except (EOFError, OSError):
            return
        try:
            out: tuple[str, Any] = ("ok", fn(*args))
        except Exception as e:  # noqa: BLE001 - the caller decides what a failure means; the worker lives on
            out = ("raised", f"{type(e).__name__}: {e}")
        conn.send(out)


class _Child:
    def __init__(
        self, ctx: Any, warm: Callable[..., Any] | None, warm_args: Sequence[Any], memory_bytes: int | None
    ) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, args=(child, warm, tuple(warm_args), memory_bytes), daemon=True)
        self.proc.start()
        child.close()
        self.ready = False

    def call(self, fn: Callable[..., Any], args: Sequence[Any], timeout_s: float) -> tuple[str, Any]:
        if not self.ready:  # a new worker loads first; its warm-up is not the job's time
            if not self.conn.poll(WARM_TIMEOUT_S):
                self.kill()
                raise WorkerTimedOut(f"a new worker did not start within {WARM_TIMEOUT_S:g} s")
            try:
                self.conn.recv()
            except (EOFError, OSError):
                self.proc.join(timeout=5)
                raise WorkerCrashed(self.proc.exitcode) from None
            self.ready = True
        try:
            self.conn.send((fn, tuple(args)))
        except (BrokenPipeError, ConnectionError, OSError):
            self.proc.join(timeout=5)
            raise WorkerCrashed(self.proc.exitcode) from None
        if not self.conn.poll(timeout_s):
            self.kill()
            raise WorkerTimedOut(f"the job ran longer than {timeout_s:g} s; its worker was stopped")
        try:
            return self.conn.recv()  # type: ignore[no-any-return]
        except (EOFError, OSError):
            self.proc.join(timeout=5)
            raise WorkerCrashed(self.proc.exitcode) from None

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(timeout=5)
        self.conn.close()


class ProcessWorkers:
    """``count`` worker processes; :meth:`run` blocks until one is free (callers bound their own concurrency).

    ``warm(*warm_args)`` runs once in each new child before its first job (load a model, open a store)."""

    def __init__(
        self,
        count: int,
        warm: Callable[..., Any] | None = None,
        warm_args: Sequence[Any] = (),
        memory_bytes: int | None = WORKER_MEMORY_BYTES,
    ) -> None:
        self._ctx = mp.get_context("spawn")
        self._warm, self._warm_args = warm, tuple(warm_args)
        self._memory_bytes = memory_bytes
        self._idle: queue.Queue[_Child] = queue.Queue()
        self._lock = threading.Lock()
        self._children: list[_Child] = []
        self._closed = False
        for _ in range(count):
            self._idle.put(self._spawn())

    def _spawn(self) -> _Child:
        child = _Child(self._ctx, self._warm, self._warm_args, self._memory_bytes)
        with self._lock:
            self._children.append(child)
        return child

    def run(self, fn: Callable[..., Any], args: Sequence[Any], timeout_s: float) -> tuple[str, Any]:
        """Run ``fn(*args)`` in a worker: ("ok", its result) or ("raised", "Type: message"); raises
        :class:`WorkerCrashed` or :class:`WorkerTimedOut` after replacing the worker."""
        child = self._idle.get()
        try:  # the slot always goes back, even if a replacement cannot start (the pool never shrinks)
            if not child.proc.is_alive():  # killed while idle: a fresh one takes the job
                child = self._replace(child)
            return child.call(fn, args, timeout_s)
        except (WorkerCrashed, WorkerTimedOut):
            child = self._replace(child)
            raise
        finally:
            self._idle.put(child)

    def _replace(self, child: _Child) -> _Child:
        child.kill()
        with self._lock:
            if child in self._children:
                self._children.remove(child)
            if self._closed:
                return child  # the pool is closing: nothing new is started
        return self._spawn()

    def close(self) -> None:
        with self._lock:
            self._closed = True
            children, self._children = self._children, []
        for c in children:
            c.kill()
