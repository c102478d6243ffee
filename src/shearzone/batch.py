"""Batch PIV: many frame folders in one call, one ``piv.nc`` each, resumable, locally or on Dask.

- Each folder ``.../NAME`` gives ``OUTDIR/NAME.nc``. A folder whose ``NAME.nc`` is already there
  (and readable) is kept and skipped, so an interrupted batch resumes where it stopped; ``force``
  measures every folder again. Outputs are written atomically by this process as results come
  back, so a file that exists is complete.
- A folder that fails (bad frames, a calibration refusal, ...) gives one line naming it and the
  reason; the others go on. :class:`BatchResult` lists what was written, skipped and failed.
- Locally every core is used: the PIV kernels of one folder already run on all cores (numba
  threads), so by default folders run one at a time in this process on machines of up to 7
  cores, and in ``cpu_count // 4`` processes (each with its share of the threads) above. On
  this 2-core machine, under load, 10 demo folders took 21-24 s in one process and 29-31 s in
  two (process start and contention cost more than they gain). ``workers`` sets the number.
- With ``scheduler="tcp://host:8786"`` each folder is one task on a Dask cluster
  (``pip install 'shearzone[dask]'``); the workers must see the frame folders under the same
  (absolute) paths, e.g. on a shared file system. The task returns the dataset and this process
  writes it, so no worker writes netCDF (not safe from several threads of one process).
- A folder's warnings (an axis the flow moved, an omega0 that may be off by more than its error,
  ...) are caught where it ran, in a worker process or on the cluster, and issued again here,
  once each, led by the folder's name: in a worker they would reach no terminal, and unnamed
  they would not say which of many runs they are about.
"""

from __future__ import annotations

import os
import sys
import threading
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import xarray as xr

from shearzone._files import write_netcdf_atomic
from shearzone._progress import Progress
from shearzone.errors import InputError, ShearzoneError

__all__ = ["BatchResult", "is_done", "output_path", "run_piv_batch"]


@dataclass(frozen=True)
class BatchResult:
    """What a batch did.

    Attributes
    ----------
    written : tuple of pathlib.Path
        piv.nc files measured in this call.
    skipped : tuple of pathlib.Path
        piv.nc files that were already there (kept).
    failed : tuple of (pathlib.Path, str)
        Frame folders that failed, with the reason.
    """

    written: tuple[Path, ...]
    skipped: tuple[Path, ...]
    failed: tuple[tuple[Path, str], ...]


def output_path(folder: str | os.PathLike[str], output_dir: str | os.PathLike[str]) -> Path:
    """``output_dir / <folder name>.nc`` (a video ``run1.mp4`` gives ``run1.nc``)."""
    f = Path(folder)
    name = f.stem if f.is_file() else f.name
    return Path(output_dir) / f"{name}.nc"


def is_done(path: str | os.PathLike[str]) -> bool:
    """True when `path` is a readable piv.nc (it has ``omega_norm(r)``)."""
    p = Path(path)
    if not p.is_file():
        return False
    try:
        with xr.open_dataset(p) as ds:
            return "omega_norm" in ds and "r" in ds.coords
    except (OSError, ValueError):
        return False


def _init_worker(threads: int) -> None:
    try:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    except ImportError:  # pragma: no cover - numba is a base dependency
        pass


#: What a folder's PIV returns to the batch: its dataset, and each warning it gave (category,
#: message), in order, once each.
_Said = list[tuple[type[Warning], str]]


#: One folder's PIV at a time in a process. A Dask worker runs several tasks at once in threads
#: of one process (``nthreads``), but what a run sets is the process's: its caught warnings
#: (``warnings.catch_warnings`` swaps the module's filters and ``showwarning``, so runs in
#: two threads would record each other's warnings, or lose them) and OpenCV's and numba's
#: thread counts (:func:`~shearzone.piv.accumulate.single_threaded`). Each run uses every core
#: by itself (its reading threads), so little is lost.
_PIV_LOCK = threading.Lock()


def _piv_task(folder: str, options: dict[str, Any]) -> tuple[xr.Dataset, _Said]:
    """One folder's PIV, in memory (the caller writes it), with the warnings it gave."""
    from shearzone.piv import run_piv

    with _PIV_LOCK, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = run_piv(folder, output=None, progress=False, **options)
    said = list(dict.fromkeys((w.category, str(w.message)) for w in caught))
    return ds, said


def _warn_for(src: Path, said: _Said) -> None:
    """Issue a folder's warnings again in this process, each led by the folder's name."""
    name = output_path(src, ".").stem
    for category, message in said:
        warnings.warn(f"{name}: {message}", category, stacklevel=5)  # run_piv_batch's caller


def _message(exc: BaseException) -> str:
    if isinstance(exc, ShearzoneError):
        return str(exc)
    return f"internal error {type(exc).__name__}: {exc}"


def run_piv_batch(
    folders: Sequence[str | os.PathLike[str]],
    output_dir: str | os.PathLike[str],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    force: bool = False,
    progress: bool | None = None,
    report: Callable[[str], None] | None = None,
    **piv_options: Any,
) -> BatchResult:
    """Measure every frame folder into ``output_dir/<name>.nc``, skipping those already done.

    Parameters
    ----------
    folders : sequence of path-like
        Frame folders (or videos), each with its ``experiment.toml``.
    output_dir : path-like
        Folder for the piv.nc files (created).
    scheduler : str, optional
        Dask scheduler address; default: local processes.
    workers : int, optional
        Local processes (default ``cpu_count // 4``, at least 1); 1 runs in this process, whose
        PIV kernels use every core.
    force : bool
        Measure folders whose piv.nc exists again (replacing it).
    progress : bool, optional
        Progress bar on stderr (default: when it is a terminal).
    report : callable, optional
        Called with one line per failing folder (default: written to stderr).
    **piv_options
        Keyword arguments of :func:`~shearzone.piv.run_piv` given to every folder (method
        options, experiment overrides).

    Returns
    -------
    BatchResult

    Warns
    -----
    Warning
        Each warning a folder's PIV gave, with its category, once, led by the folder's name
        (``"run3: ..."``), in every mode (this process, local processes, Dask).

    Raises
    ------
    InputError
        No folder, two folders with one name (their outputs would collide), an unknown
        option, or no Dask for `scheduler`.
    """
    if not folders:
        raise InputError("no frame folder given")
    srcs = [Path(f).absolute() for f in folders]
    outs = [output_path(f, output_dir) for f in srcs]
    seen: dict[Path, Path] = {}
    for s, o in zip(srcs, outs, strict=True):
        if o in seen:
            raise InputError(
                f"{seen[o]} and {s} would both write {o.name}: give the folders distinct names"
            )
        seen[o] = s
    bad = sorted(set(piv_options) & {"output", "overwrite", "progress"})
    if bad:
        raise InputError(f"option(s) {', '.join(bad)} are set by the batch itself")
    out_dir = Path(output_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    say = report or (lambda line: sys.stderr.write(line + "\n"))
    skipped = [o for o in outs if not force and is_done(o)]
    todo = [(s, o) for s, o in zip(srcs, outs, strict=True) if force or o not in skipped]
    written: list[Path] = []
    failed: list[tuple[Path, str]] = []
    for s, _ in todo:
        if not s.exists():
            failed.append((s, "no such frame folder or video"))
    todo = [(s, o) for s, o in todo if s.exists()]

    def finish(
        src: Path, out: Path, got: tuple[xr.Dataset, _Said] | None, exc: BaseException | None
    ) -> None:
        if exc is None and got is not None:
            ds, said = got
            try:
                write_netcdf_atomic(ds, out, kind="piv")
                written.append(out)
            except (OSError, ShearzoneError) as err:
                exc = err
            # after the write: where warnings are errors (python -W error), the file is there
            _warn_for(src, said)
            if exc is None:
                return
        msg = _message(exc) if exc is not None else "no result"
        failed.append((src, msg))

    with Progress(len(todo), "piv batch", enabled=progress) as bar:
        if scheduler:
            _run_dask(scheduler, todo, piv_options, finish, bar.update)
        else:
            n = workers or max(1, (os.cpu_count() or 1) // 4)
            _run_local(max(1, min(n, len(todo))), todo, piv_options, finish, bar.update)
    for src, msg in failed:
        say(f"piv batch: {src}: failed: {msg}")
    order = {o: i for i, o in enumerate(outs)}
    return BatchResult(
        tuple(sorted(written, key=order.__getitem__)),
        tuple(skipped),
        tuple(sorted(failed, key=lambda f: srcs.index(f[0]) if f[0] in srcs else 0)),
    )


def _run_local(
    n: int,
    todo: list[tuple[Path, Path]],
    options: dict[str, Any],
    finish: Callable[..., None],
    done: Callable[[], None],
) -> None:
    if not todo:
        return
    if n == 1:
        for src, out in todo:
            try:
                got = _piv_task(str(src), options)
            except Exception as exc:  # one folder's failure must not stop the batch
                finish(src, out, None, exc)
            else:
                finish(src, out, got, None)
            done()
        return
    import multiprocessing

    threads = max(1, (os.cpu_count() or 1) // n)
    # spawn: numba's thread pool in this process must not be forked mid-state.
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        n, mp_context=ctx, initializer=_init_worker, initargs=(threads,)
    ) as ex:
        futures = {ex.submit(_piv_task, str(s), options): (s, o) for s, o in todo}
        for fut in as_completed(futures):
            src, out = futures[fut]
            exc = fut.exception()
            finish(src, out, None if exc else fut.result(), exc)
            done()


def _run_dask(
    address: str,
    todo: list[tuple[Path, Path]],
    options: dict[str, Any],
    finish: Callable[..., None],
    done: Callable[[], None],
) -> None:
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
    except ImportError:
        raise InputError(
            "--scheduler needs Dask: pip install 'shearzone[dask]' (or run without it)"
        ) from None
    try:
        client = Client(address, timeout="10s")
    except OSError as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address} ({exc})") from None
    with client:
        futures = {}
        for s, o in todo:
            fut = client.submit(_piv_task, str(s), options, pure=False)
            futures[fut] = (s, o)
        for fut in dask_completed(list(futures)):
            src, out = futures[fut]
            if fut.status == "error":
                finish(src, out, None, fut.exception())
            else:
                finish(src, out, fut.result(), None)
            done()
