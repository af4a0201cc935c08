"""Studies: many solves of one scene, run on Dask distributed (``pd-implicit sweep``, :func:`sweep`).

A study file (``shared/interface.md``, "Studies")::

    base = "scene.toml"          # the scene, relative to the study file
    # mode = "zip"               # pair the axes element by element (default: the full product)
    [[vary]]
    key = "plate.thickness"      # any key --set accepts, e.g. "crack[0].end"
    values = [0.1, 0.2, 0.5]

Every case is the base scene with one value per axis applied exactly as ``--set`` applies it
(:func:`pd_implicit.scene.assign`). Cases run as Dask tasks: on a local cluster of N worker processes
(one task at a time per worker, each with its share of the cores as Numba threads) or on an existing
cluster (``--scheduler tcp://host:port``). A worker returns the case's row, its SUMMARY.json and (with
``save_fields``) its RESULT.npz bytes; the client writes ``DIR/cases/<n>/`` and ``DIR/results.csv``, so the
workers need no shared file system. A case that fails (invalid input, a solver error, out of memory, a worker
lost) is a row with ``status = failed`` and its error (and ``cases/<n>/FAILED.json``); the study goes on.
``resume`` skips every case whose SUMMARY.json is there and was written for the same scene (its
``study_case.scene_sha256``), and the cases whose input was invalid for that scene (they would fail again);
it runs the rest (failed solves, new cases).
"""
from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import itertools
import json
import math
import os
import platform
import time
from dataclasses import dataclass

from .errors import InputError, SceneError
from .io.results import TIP_KEYS, as_table  # TIP_KEYS: the fracture columns of results.csv, per tip (tip0_K1_mean)
from .scene import assign, parse_key, parse_text, scene_from_dict

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["Study", "add_dask_arguments", "load_study", "machine_line", "read_csv", "run_tasks", "sweep", "timed",
           "write_csv"]


@dataclass(frozen=True)
class Study:
    base_text: str                  # the base scene's TOML text
    base_path: str
    keys: tuple[str, ...]           # the varied keys, in the order of the [[vary]] tables
    cases: tuple[tuple, ...]        # one tuple of values per case (same order as keys)
    mode: str = "product"

    def case_document(self, n: int) -> dict:
        """Case ``n``'s scene document: the base with this case's values set as --set sets them."""
        data = parse_text(self.base_text)
        for key, value in zip(self.keys, self.cases[n]):
            assign(data, parse_key(key, f"vary[{self.keys.index(key)}].key"), value, f"{key}={value!r}",
                   f"vary[{self.keys.index(key)}].key")
        return data


def _fingerprint(data: dict) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=repr).encode()).hexdigest()


def load_study(path) -> Study:
    """Read and check a study file (InputError naming ``study``, ``base``, ``mode`` or ``vary[i]...``)."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.loads(fh.read().decode("utf-8"))
    except OSError as exc:
        raise InputError("study", f"cannot read {path}: {exc.strerror}") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError("study", f"{path} is not a TOML study file ({exc})") from None
    for key in data:
        if key not in ("base", "mode", "vary"):
            raise InputError(key, "unknown key of a study (known: base, mode, vary)")
    if not isinstance(data.get("base"), str):
        raise InputError("base", "missing: the path of the base scene (relative to the study file)")
    base = os.path.join(os.path.dirname(os.path.abspath(path)), data["base"])
    try:
        with open(base, encoding="utf-8") as fh:
            base_text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("base", f"cannot read the base scene {base}: {getattr(exc, 'strerror', exc)}") from None
    scene_from_dict(parse_text(base_text))          # the base itself must be a valid scene
    mode = data.get("mode", "product")
    if mode not in ("product", "zip"):
        raise InputError("mode", f"must be 'product' or 'zip', got {mode!r}")
    vary = data.get("vary")
    if not isinstance(vary, list) or not vary or not all(isinstance(v, dict) for v in vary):
        raise InputError("vary", "needs at least one [[vary]] table with key and values")
    keys, axes = [], []
    for i, v in enumerate(vary):
        for k in v:
            if k not in ("key", "values"):
                raise InputError(f"vary[{i}].{k}", "unknown key (known: key, values)")
        if not isinstance(v.get("key"), str):
            raise InputError(f"vary[{i}].key", "missing: the scene key to vary, as --set names it")
        parse_key(v["key"], f"vary[{i}].key")
        if not isinstance(v.get("values"), list) or not v["values"]:
            raise InputError(f"vary[{i}].values", "must be a non-empty list")
        keys.append(v["key"])
        axes.append(v["values"])
    if len(set(keys)) != len(keys):
        raise InputError("vary", "a key is varied twice")
    if mode == "zip":
        if len({len(a) for a in axes}) != 1:
            raise InputError("vary", "mode = 'zip' needs axes of equal length")
        cases = tuple(zip(*axes))
    else:
        cases = tuple(itertools.product(*axes))
    return Study(base_text=base_text, base_path=base, keys=tuple(keys), cases=cases, mode=mode)


# ------------------------------------------------------------------ one case (runs on a worker)
def run_case(n: int, data: dict, save_fields: bool = False) -> dict:
    """Solve one case's scene document; returns ``{"n", "status", "row", "summary", "npz", "error"}`` and
    never raises for a failure of the case itself (it is reported in the dict)."""
    t0 = time.perf_counter()
    out = {"n": n, "status": "failed", "summary": None, "npz": None, "error": "", "seconds": 0.0}
    try:
        from .io.results import summary_dict, write_npz
        from .pipeline import run

        scene = scene_from_dict(data)
        res = run(scene)
        summary = summary_dict(res)
        out["summary"] = summary
        out["status"] = "ok" if res.converged else "not converged"
        if save_fields:
            buf = io.BytesIO()
            write_npz(res, buf)
            out["npz"] = buf.getvalue()
    except InputError as exc:
        out["error"] = f"invalid input: {exc}"
    except MemoryError:
        out["error"] = "out of memory on the worker"
    except Exception as exc:        # a solver error or a bug: recorded, the study goes on
        out["error"] = f"{type(exc).__name__}: {exc}"
    out["seconds"] = time.perf_counter() - t0
    return out


# ------------------------------------------------------------------ the study (runs on the client)
def _row(study: Study, n: int, rec: dict) -> dict:
    row = {"case": n}
    for key, value in zip(study.keys, study.cases[n]):
        row[key] = json.dumps(value) if isinstance(value, (list, dict)) else value
    s = rec.get("summary") or {}
    sv = s.get("solver", {})
    row.update(status=rec["status"], converged=sv.get("converged", ""), dofs=s.get("dofs", ""),
               solve_s=round(s.get("timings_s", {}).get("solve", float("nan")), 4) if s else "",
               method=sv.get("method", ""), iterations=sv.get("iterations", ""),
               relative_residual=sv.get("relative_residual", ""), error=rec.get("error", ""))
    for i, tip in enumerate(s.get("fracture") or []):
        for k in TIP_KEYS:
            row[f"tip{i}_{k}"] = tip.get(k, "")
    return row


def _case_dir(out: str, n: int) -> str:
    return os.path.join(out, "cases", str(n))


def _done_before(out: str, n: int, fingerprint: str) -> dict | None:
    """The record of case n from an earlier run of the same scene: its SUMMARY.json, or its FAILED.json when
    the case's input was invalid (that fails the same way again); None when it must run."""
    d = _case_dir(out, n)
    for name in ("SUMMARY.json", "FAILED.json"):
        try:
            with open(os.path.join(d, name)) as fh:
                s = json.load(fh)
        except (OSError, ValueError):
            continue
        meta = s.get("study_case") or {}
        if meta.get("scene_sha256") != fingerprint:
            continue
        if name == "SUMMARY.json" and meta.get("status") in ("ok", "not converged"):
            return {"n": n, "status": meta["status"], "summary": s, "error": "", "seconds": 0.0, "npz": None}
        if name == "FAILED.json" and str(s.get("error", "")).startswith("invalid input"):
            return {"n": n, "status": "failed", "summary": None, "error": s["error"], "seconds": 0.0, "npz": None}
    return None


def _write_case(out: str, n: int, rec: dict, fingerprint: str) -> None:
    d = _case_dir(out, n)
    os.makedirs(d, exist_ok=True)
    if rec.get("summary") is not None:
        s = dict(rec["summary"])
        s["study_case"] = {"case": n, "status": rec["status"], "scene_sha256": fingerprint}
        with open(os.path.join(d, "SUMMARY.json"), "w") as fh:
            json.dump(s, fh, indent=2)
            fh.write("\n")
    else:
        with open(os.path.join(d, "FAILED.json"), "w") as fh:
            json.dump({"error": rec.get("error", ""),
                       "study_case": {"case": n, "status": rec["status"], "scene_sha256": fingerprint}}, fh, indent=2)
            fh.write("\n")
    if rec.get("npz"):
        with open(os.path.join(d, "RESULT.npz"), "wb") as fh:
            fh.write(rec["npz"])


def _write_table(out: str, rows: list) -> str:
    return write_csv(os.path.join(out, "results.csv"), sorted(rows, key=lambda r: r["case"]), fmt=".10g")


def write_csv(path: str, rows: list, *, fmt: str | None = None, fields=None, comments=(), append: bool = False,
              lineterminator: str = "\r\n") -> str:
    """Write the dicts ``rows`` to the CSV ``path``: the columns ``fields`` (default: every key, in the order they
    first appear), finite floats formatted by ``fmt`` (default: as they are), ``comments`` as leading ``# `` lines.
    ``append``: add the rows to the file, without a header. Used by :func:`sweep` and the ``validation/`` studies."""
    if fields is None:
        fields = []
        for r in rows:
            fields += [k for k in r if k not in fields]
    with open(path, "a" if append else "w", newline="") as fh:
        fh.writelines(f"# {c}{lineterminator}" for c in comments)
        w = csv.DictWriter(fh, fieldnames=fields, restval="", lineterminator=lineterminator)
        if not append:
            w.writeheader()
        for r in rows:
            w.writerow({k: (format(v, fmt) if fmt and isinstance(v, float) and math.isfinite(v) else v)
                        for k, v in r.items()})
    return path


def read_csv(path: str) -> list[dict]:
    """The rows of the CSV ``path`` as dicts of strings."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def timed(fn, *args, **kwargs):
    """``(fn(*args, **kwargs), wall seconds, process CPU seconds)``: the timing of the ``validation/`` studies."""
    t, c = time.perf_counter(), time.process_time()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - t, time.process_time() - c


def machine_line() -> str:
    """The date, the machine and its load, printed beside measured times (a shared machine: compare ratios)."""
    load = " / ".join(f"{v:.2f}" for v in os.getloadavg())
    return (f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {platform.processor() or platform.machine()}, "
            f"{os.cpu_count()} cores; load average {load} (1 / 5 / 15 min)")


def add_dask_arguments(parser, what: str = "the solves") -> None:
    """``--workers N`` / ``--scheduler ADDRESS`` of a command or study whose tasks go to :func:`run_tasks`."""
    parser.add_argument("--workers", type=int, metavar="N", help=f"run {what} on a local Dask cluster of N processes")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help=f"run {what} on an existing Dask cluster (tcp://host:port)")


def sweep(study, client=None, *, out: str = "pd-implicit-sweep", workers: int | None = None,
          scheduler: str | None = None, resume: bool = False, save_fields: bool = False, progress=None):
    """Run a study (a :class:`Study` or the path of a study file) and return its table: a pandas DataFrame
    when pandas is installed, else a list of dicts (one per case, as in ``results.csv``).

    ``client``: a ``distributed.Client`` to use; else one is made for ``scheduler`` (an address) or a local
    cluster of ``workers`` processes (default: the number of cores), and closed at the end.
    ``progress``: None = a tqdm bar when stderr is a terminal."""
    if not isinstance(study, Study):
        study = load_study(study)
    os.makedirs(out, exist_ok=True)
    docs, prints, rows, pending = {}, {}, {}, []
    for n in range(len(study.cases)):
        try:
            docs[n] = study.case_document(n)
        except SceneError as exc:          # a value that cannot be set: the case fails, the study goes on
            rows[n] = _row(study, n, {"status": "failed", "error": f"invalid input: {exc}"})
            continue
        prints[n] = _fingerprint(docs[n])
        rec = _done_before(out, n, prints[n]) if resume else None
        if rec is not None:
            rows[n] = _row(study, n, rec)
        else:
            pending.append(n)
    if pending:
        rows.update(_run_pending(study, docs, prints, pending, client, out, workers, scheduler, save_fields,
                                 progress))
    table = [rows[n] for n in sorted(rows)]
    _write_table(out, table)
    return as_table(table)


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A Dask client for ``scheduler`` (an address) or a local cluster of ``workers`` processes (one task
    at a time each, ``NUMBA_NUM_THREADS`` = their share of the cores), closed on exit; ``None`` when
    neither is asked for."""
    if not (workers or scheduler):
        yield None
        return
    from distributed import Client, LocalCluster

    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise InputError("--scheduler", f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    else:
        n = workers
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               env={"NUMBA_NUM_THREADS": str(_threads_per_worker(n))})
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _threads_per_worker(workers: int) -> int:
    return max(1, (os.cpu_count() or 1) // max(1, workers))


def _call(fn, item, numba_threads):
    """``fn(item)`` on a worker, with ``numba_threads`` Numba threads when given."""
    if numba_threads:
        import numba

        numba.set_num_threads(max(1, min(int(numba_threads), numba.config.NUMBA_NUM_THREADS)))
    return fn(item)


def run_tasks(fn, items, *, client=None, workers: int | None = None, scheduler: str | None = None,
              on_error=None):
    """Yield ``(i, fn(items[i]))`` for every item as it finishes: the one execution path of every study
    (:func:`sweep`, ``pd-implicit validate``, the scripts in ``validation/``).

    With no ``client``, ``workers`` or ``scheduler`` the items run here, one after the other, in order.
    Otherwise each is a Dask task (``pure=False``, no retries): on ``client``, or on a cluster made here for
    ``scheduler`` (its workers keep their settings) or for a local cluster of ``workers`` processes (each
    task gets its worker's share of the cores as Numba threads), closed when the generator ends. ``fn`` must
    be picklable (a module-level function; ``validation/`` scripts run as ``__main__`` are pickled by value).
    ``on_error(i, exc)``: the value to yield when item i raised or its worker was lost; without it the
    exception propagates."""
    items = list(items)
    if client is None and not (workers or scheduler):
        for i, item in enumerate(items):
            try:
                value = fn(item)
            except Exception as exc:
                if on_error is None:
                    raise
                value = on_error(i, exc)
            yield i, value
        return
    if client is None:
        threads = None if scheduler else _threads_per_worker(workers)
        with dask_client(workers, scheduler) as own:
            yield from _submitted(own, fn, items, threads, on_error)
        return
    yield from _submitted(client, fn, items, None, on_error)


def _submitted(client, fn, items, threads, on_error):
    from distributed import as_completed

    futures = {client.submit(_call, fn, item, threads, pure=False, retries=0): i for i, item in enumerate(items)}
    try:
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                value = fut.result()
            except Exception as exc:       # the task raised, its worker died (killed, out of memory) or it was lost
                if on_error is None:
                    raise
                value = on_error(i, exc)
            yield i, value
    finally:
        client.cancel(list(futures))       # nothing left running when the caller stops early


def _run_pending(study, docs, prints, pending, client, out, workers, scheduler, save_fields, progress) -> dict:
    """Run the pending cases (:func:`run_tasks`), writing each case's files as it finishes."""
    def lost(i, exc):
        return {"n": pending[i], "status": "failed", "summary": None, "npz": None,
                "error": f"worker lost: {type(exc).__name__}: {exc}"}

    rows = {}
    bar = _bar(progress, len(pending))
    failed = 0
    try:
        tasks = [(n, docs[n], save_fields) for n in pending]
        if client is None and not scheduler:
            workers = workers or os.cpu_count() or 1      # a study always runs on Dask (default: one worker per core)
        for _, rec in run_tasks(_case_task, tasks, client=client, workers=workers, scheduler=scheduler,
                                on_error=lost):
            n = rec["n"]
            _write_case(out, n, rec, prints[n])
            rows[n] = _row(study, n, rec)
            failed += rec["status"] == "failed"
            if bar is not None:
                bar.set_postfix_str(f"failed {failed}", refresh=False)
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return rows


def _case_task(task):
    n, data, save_fields = task
    return run_case(n, data, save_fields)


def _bar(progress, total):
    import sys

    if progress is None:
        progress = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="cases", unit="case", file=sys.stderr)
