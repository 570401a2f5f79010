"""``batch MANIFEST``: many ``apply`` jobs, in parallel on a local process pool or on a Dask cluster.

A manifest is JSON (a list of objects, or ``{"jobs": [...]}``) or CSV with a header row. Each job has
``stage``, ``output``, and ``text`` or ``text_file``; optional ``report``, ``assign`` (list of
``PRIM=PROMPT``; in CSV separated by ``;``), ``predictor``, ``variants``. Relative paths are relative to
the manifest's folder. Every job is checked before any runs; a job's failure is recorded and the others go
on. Each job calls :func:`usd_text2mat.app.apply_file.apply_file` in a worker - the function the ``apply``
command calls - so a job behaves exactly as the CLI does.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..core.errors import InputError, InputNotFoundError, Text2MatError
from .apply_file import ApplyOptions, apply_file, parse_assign_items, read_text_file

__all__ = ["BatchSummary", "Job", "JobResult", "load_manifest", "run_jobs", "summary"]

FIELDS = {"stage", "output", "text", "text_file", "report", "assign", "predictor", "variants"}


@dataclass(frozen=True)
class Job:
    """One ``apply`` run, with absolute paths."""

    index: int
    stage: str
    output: str
    text: str | None = None
    text_file: str | None = None
    report: str | None = None
    assign: tuple[str, ...] = ()
    predictor: str | None = None
    variants: int = 0


@dataclass
class JobResult:
    index: int
    stage: str
    output: str
    exit_code: int
    error: str | None = None
    bindings: int = 0
    unmatched: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.exit_code == 0


def _rows(path: Path) -> list[dict[str, Any]]:
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"manifest {path}: not UTF-8 (byte {e.start})") from e
    if path.suffix.lower() == ".csv":
        rows: list[dict[str, Any]] = []
        for row in csv.DictReader(io.StringIO(text)):
            rows.append({k.strip(): (v.strip() if isinstance(v, str) else v) for k, v in row.items() if k and v})
        return rows
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"manifest {path}: invalid JSON at line {e.lineno} column {e.colno}: {e.msg}") from e
    if isinstance(doc, dict) and "jobs" in doc:
        doc = doc["jobs"]
    if not isinstance(doc, list) or not all(isinstance(r, dict) for r in doc):
        raise InputError(f"manifest {path}: expected a list of job objects (or {{'jobs': [...]}})")
    return doc


def load_manifest(path: str | Path) -> list[Job]:
    """Read and check a manifest; raises with the job number and field for the first problem."""
    p = Path(path)
    if not p.exists():
        raise InputNotFoundError(f"manifest {str(path)!r} does not exist")
    if not p.is_file():
        raise InputError(f"manifest {str(path)!r} is not a file")
    base = p.resolve().parent
    rows = _rows(p)
    if not rows:
        raise InputError(f"manifest {p}: no jobs")

    def resolve(v: Any) -> str:
        q = Path(str(v)).expanduser()
        return str(q if q.is_absolute() else base / q)

    jobs: list[Job] = []
    outputs: dict[str, int] = {}
    for i, r in enumerate(rows, 1):
        where = f"manifest {p.name}, job {i}"
        unknown = set(r) - FIELDS
        if unknown:
            raise InputError(f"{where}: unknown field(s) {sorted(unknown)}; expected some of {sorted(FIELDS)}")
        for need in ("stage", "output"):
            if not r.get(need):
                raise InputError(f"{where}: '{need}' is missing")
        if bool(r.get("text")) == bool(r.get("text_file")):
            raise InputError(f"{where}: give exactly one of 'text' or 'text_file'")
        assign = r.get("assign") or ()
        if isinstance(assign, str):
            assign = [a for a in assign.split(";") if a.strip()]
        if not isinstance(assign, list | tuple) or not all(isinstance(a, str) for a in assign):
            raise InputError(f"{where}: 'assign' must be a list of PRIM=PROMPT strings")
        try:
            variants = int(r.get("variants") or 0)
        except (TypeError, ValueError):
            raise InputError(f"{where}: 'variants' must be a whole number, got {r.get('variants')!r}") from None
        out = resolve(r["output"])
        if out in outputs:
            raise InputError(f"{where}: output {out} is also job {outputs[out]}'s output")
        outputs[out] = i
        jobs.append(
            Job(
                index=i,
                stage=resolve(r["stage"]),
                output=out,
                text=str(r["text"]) if r.get("text") else None,
                text_file=resolve(r["text_file"]) if r.get("text_file") else None,
                report=resolve(r["report"]) if r.get("report") else None,
                assign=tuple(assign),
                predictor=str(r["predictor"]) if r.get("predictor") else None,
                variants=variants,
            )
        )
    return jobs


def run_job(job: Job) -> JobResult:
    """Run one job in this process: :func:`usd_text2mat.app.apply_file.apply_file`, errors as a failed result."""

    try:
        text = job.text if job.text is not None else read_text_file(str(job.text_file))
        opts = ApplyOptions(
            stage=job.stage,
            output=job.output,
            text=text,
            extra=tuple(parse_assign_items(job.assign)),
            report=job.report,
            predictor=job.predictor,
            variants=job.variants,
        )
        done = apply_file(opts)
    except Text2MatError as e:
        return JobResult(job.index, job.stage, job.output, e.exit_code, str(e))
    except Exception as e:  # noqa: BLE001 - a worker must always report back
        return JobResult(job.index, job.stage, job.output, 1, f"internal error: {type(e).__name__}: {e}")
    return JobResult(
        job.index,
        job.stage,
        job.output,
        0,
        bindings=len(done.report.decisions.bindings),
        unmatched=len(done.report.decisions.unmatched),
        extra={"warnings": done.warnings},
    )


def _progress(total: int, show: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc="batch", unit="job", disable=not show)


def run_jobs(
    jobs: Sequence[Job], workers: int | None = None, dask: str | None = None, progress: bool = True
) -> list[JobResult]:
    """Run ``jobs`` on a local process pool (``workers`` processes) or a Dask scheduler; results in job order."""
    results: dict[int, JobResult] = {}
    bar = _progress(len(jobs), progress)
    try:
        if dask:
            for r in _run_dask(jobs, dask):
                results[r.index] = r
                bar.update(1)
        else:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor, as_completed

            n = max(1, min(workers or multiprocessing.cpu_count(), len(jobs)))
            ctx = multiprocessing.get_context("spawn")  # no forked USD/Chroma state in workers
            with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
                futures = {pool.submit(run_job, j): j for j in jobs}
                for fut in as_completed(futures):
                    j = futures[fut]
                    try:
                        r = fut.result()
                    except Exception as e:  # noqa: BLE001 - a crashed worker fails its job only
                        r = JobResult(j.index, j.stage, j.output, 1, f"worker failed: {type(e).__name__}: {e}")
                    results[r.index] = r
                    bar.update(1)
    finally:
        bar.close()
    return [results[j.index] for j in jobs]


def _run_dask(jobs: Sequence[Job], address: str) -> Iterable[JobResult]:
    try:
        from distributed import Client, as_completed
    except ImportError as e:
        raise InputError("--dask needs dask.distributed: pip install 'usd_text2mat[dask]'") from e
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as e:
        raise InputError(f"--dask {address}: could not connect to the scheduler ({e})") from e
    try:
        futures = client.map(run_job, list(jobs), pure=False)
        by_key = {f.key: j for f, j in zip(futures, jobs, strict=True)}
        for fut in as_completed(futures):
            j = by_key[fut.key]
            try:
                yield fut.result()
            except Exception as e:  # noqa: BLE001 - a lost worker fails its job only
                yield JobResult(j.index, j.stage, j.output, 1, f"dask worker failed: {type(e).__name__}: {e}")
    finally:
        client.close()


@dataclass(frozen=True)
class BatchSummary:
    """Every job's result in manifest order, and how many succeeded and failed."""

    jobs: tuple[JobResult, ...]
    succeeded: int
    failed: int

    def to_json_dict(self) -> dict[str, Any]:
        """The JSON ``batch --json`` prints: ``{"jobs": [... with "ok"], "succeeded", "failed"}``."""
        return {
            "jobs": [asdict(r) | {"ok": r.ok} for r in self.jobs],
            "succeeded": self.succeeded,
            "failed": self.failed,
        }


def summary(results: Sequence[JobResult]) -> BatchSummary:
    """The batch's results and its counts."""
    return BatchSummary(tuple(results), sum(r.ok for r in results), sum(not r.ok for r in results))
