"""The service's bounded work: a thread pool with a waiting limit (503 past it) and a time limit (504), and one
batcher thread that merges concurrent ``/v1/predict`` requests into one encoder batch."""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

from ..predictors.prompt import check_prompt
from .service_api import ServiceError


class PredictBatcher:
    """One thread that answers every ``/v1/predict``: requests that arrive while it computes are merged into
    one ``predict`` call (one encoder batch), so concurrent clients share the encoder instead of competing
    for the two cores with one onnxruntime run each."""

    def __init__(self, predict: Callable[[list[str], str | None], list[Any]]) -> None:
        self._predict = predict
        self._queue: list[tuple[list[str], str | None, Future[Any]]] = []
        self._cv = threading.Condition()
        self._closed = False
        self._thread = threading.Thread(target=self._loop, name="usd_text2mat-predict", daemon=True)
        self._thread.start()

    def submit(self, prompts: list[str], predictor: str | None) -> Future[Any]:
        fut: Future[Any] = Future()
        with self._cv:
            if self._closed:
                raise RuntimeError("closed")
            self._queue.append((prompts, predictor, fut))
            self._cv.notify()
        return fut

    def _loop(self) -> None:
        while True:
            with self._cv:
                while not self._queue and not self._closed:
                    self._cv.wait()
                if self._closed and not self._queue:
                    return
                batch, self._queue = self._queue, []
            by_predictor: dict[str | None, list[tuple[list[str], Future[Any]]]] = {}
            for prompts, name, fut in batch:
                if fut.set_running_or_notify_cancel():
                    by_predictor.setdefault(name, []).append((prompts, fut))
            for name, items in by_predictor.items():
                self._answer(name, items)

    def _answer(self, name: str | None, items: list[tuple[list[str], Future[Any]]]) -> None:
        everything = list(dict.fromkeys(p for prompts, _ in items for p in prompts))
        try:
            answers = {p.prompt: p for p in self._predict(everything, name)} if len(items) > 1 else None
        except Exception:  # noqa: BLE001 - one bad request must not fail the others: answer each alone
            answers = None
        for prompts, fut in items:
            try:
                if answers is not None:
                    fut.set_result([answers[check_prompt(p)] for p in prompts])
                else:
                    fut.set_result(self._predict(prompts, name))
            except Exception as e:  # noqa: BLE001 - handed to the waiting request
                fut.set_exception(e)

    def close(self) -> None:
        with self._cv:
            self._closed = True
            self._cv.notify()
        self._thread.join(timeout=30)


class WorkQueue:
    """A bounded pool: ``workers`` threads (+ the predict batcher), ``queue`` more requests waiting, 503 beyond
    that; a per-request time limit (504)."""

    def __init__(self, workers: int, queue: int, predict: Callable[[list[str], str | None], list[Any]]) -> None:
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="usd_text2mat-serve")
        self._slots = threading.BoundedSemaphore(workers + queue)
        self.batcher = PredictBatcher(predict)

    async def run(self, fn: Callable[[], Any], timeout_s: float) -> Any:
        return await self._wait(lambda: self._pool.submit(fn), timeout_s)

    async def predict(self, prompts: list[str], predictor: str | None, timeout_s: float) -> Any:
        return await self._wait(lambda: self.batcher.submit(prompts, predictor), timeout_s)

    async def _wait(self, start: Callable[[], Future[Any]], timeout_s: float) -> Any:
        if not self._slots.acquire(blocking=False):
            raise ServiceError(503, "busy", "the service's work queue is full; retry shortly")
        try:
            fut = start()
        except RuntimeError as e:  # shutting down
            self._slots.release()
            raise ServiceError(503, "shutting_down", "the service is shutting down") from e
        fut.add_done_callback(lambda _f: self._slots.release())  # a timed-out request keeps its slot until done
        try:
            return await asyncio.wait_for(asyncio.wrap_future(fut), timeout_s)
        except TimeoutError as e:
            raise ServiceError(504, "timeout", f"the request took longer than {timeout_s:g} s") from e

    def close(self) -> None:
        self.batcher.close()
        self._pool.shutdown(wait=True, cancel_futures=True)
