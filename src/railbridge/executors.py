"""Where independent pieces of work run: in this process, in local worker processes, or on a
Dask distributed cluster -- one small interface for the runners of :mod:`.study`.

An executor maps a picklable function over argument tuples and yields ``(index, result or
exception)`` as the pieces finish, in whatever order.  The work itself is deterministic and
each piece writes its own output files atomically, so results do not depend on the executor
or on the order of completion.

- :class:`SerialExecutor`: one after another, here (the default for one worker).
- :class:`ProcessExecutor`: ``workers`` local processes (``concurrent.futures`` with the
  ``spawn`` start method: each worker imports railbridge afresh and loads the compiled
  kernels from numba's on-disk cache, so nothing is compiled per piece).
- :class:`DaskExecutor`: the pieces are submitted to an existing ``distributed`` scheduler
  (``tcp://host:port``).  A worker that dies has its pieces rescheduled by Dask on the
  others (up to ``distributed.scheduler.allowed-failures`` times), so a study survives it.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence

from .errors import CaseError

__all__ = ["SerialExecutor", "ProcessExecutor", "DaskExecutor", "make_executor", "default_workers",
           "single_threaded_blas", "check_scheduler_address"]


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class SerialExecutor:
    """Runs each piece in this process, in order (with one BLAS thread, like the workers)."""

    name = "serial"
    workers = 1

    def map_unordered(self, fn: Callable, args: Sequence[tuple]) -> Iterator[tuple[int, object]]:
        single_threaded_blas()
        for i, a in enumerate(args):
            try:
                yield i, fn(*a)
            except KeyboardInterrupt:
                raise
            except Exception as exc:  # handed to the caller, which records it
                yield i, exc

    def close(self) -> None:
        pass


_BLAS_LIMIT = None


def single_threaded_blas() -> None:
    """Limit BLAS/LAPACK (numpy's and scipy's OpenBLAS) to one thread in this process, for
    good (threadpoolctl).

    railbridge's matrices are small (hundreds of DOFs): threaded BLAS gains nothing there,
    while two worker processes each running two BLAS threads on two cores made the set-up
    of a track-and-vehicle run 10x slower (busy-waiting threads, measured).  It also makes
    every process -- this one, local workers, Dask workers (which Dask starts with one BLAS
    thread) -- sum in the same order, so their results are bit for bit equal."""
    global _BLAS_LIMIT
    if _BLAS_LIMIT is None:
        from threadpoolctl import threadpool_limits

        # threadpoolctl limits the BLAS libraries loaded now; railbridge imports scipy (and
        # numba, xarray) lazily, so a fresh worker may load them later: OpenBLAS, MKL and BLIS
        # read these variables when they load (they also reach the workers this one starts)
        for var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS"):
            os.environ[var] = "1"
        _BLAS_LIMIT = threadpool_limits(limits=1, user_api="blas")


def _worker_start() -> None:
    """Worker initializer: one BLAS thread; Ctrl-C ignored (the parent handles it and ends
    the workers, :meth:`ProcessExecutor.close`: a worker that took the terminal's SIGINT would
    print a KeyboardInterrupt traceback of its own); and on Linux be killed when the parent
    process dies, so that a killed run leaves no orphan still writing into the folder a rerun
    is rewriting."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    single_threaded_blas()
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
        except OSError:  # pragma: no cover - no glibc
            pass


class ProcessExecutor(SerialExecutor):
    """``workers`` local processes."""

    name = "processes"

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self._pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                            initializer=_worker_start)
        self._abandoned = False

    def map_unordered(self, fn, args):
        # the workers start as pieces are submitted: with SIGINT ignored here they inherit it
        # ignored from their first instruction (a fresh interpreter keeps an ignored SIGINT)
        with _sigint(signal.SIG_IGN):
            futures = {self._pool.submit(fn, *a): i for i, a in enumerate(args)}
        try:
            for f in cf.as_completed(futures):
                exc = f.exception()
                yield futures[f], exc if exc is not None else f.result()
        except BaseException:  # Ctrl-C, an error of the caller, or the caller stopped early
            # no future is cancelled here: close() ends the pool, which cancels the pieces not
            # started itself (a future cancelled here but still held by the pool made its
            # manager thread fail with a traceback when the pool broke: CPython 3.11 sets
            # BrokenProcessPool on every pending future)
            self._abandoned = True
            raise

    def close(self) -> None:
        """Shut the pool down; after an interrupted (abandoned) map, end the workers at once
        instead of waiting for the pieces they run (minutes for a study case; their files are
        written atomically, so nothing half-written is left).  A further Ctrl-C meanwhile is
        held until the workers are gone, then raised."""
        with _sigint_held():
            if self._abandoned:
                # A worker killed while it sends a result leaves part of a message in the
                # result pipe, and the pool's manager thread would wait in recv() for the rest
                # for ever (shutdown joins that thread: 1 in 4 interrupted maps of large results
                # hung, measured on CPython 3.11).  The workers' write ends close as they die;
                # with this process's own, unused one closed too the reader gets end-of-file and
                # the pool ends as broken.  (Private attributes of concurrent.futures, read
                # before anything shuts the pool down, which drops them.)
                results = getattr(self._pool, "_result_queue", None)
                terminate = getattr(self._pool, "terminate_workers", None)  # Python >= 3.14
                if terminate is not None:
                    terminate()
                else:
                    for p in list((getattr(self._pool, "_processes", None) or {}).values()):
                        p.terminate()
                writer = getattr(results, "_writer", None)
                if writer is not None:
                    writer.close()
            self._pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def _sigint(handler):
    """SIGINT handled by ``handler`` meanwhile (in the main thread; elsewhere unchanged)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@contextlib.contextmanager
def _sigint_held():
    """A Ctrl-C meanwhile is raised as KeyboardInterrupt only at the end."""
    caught = []
    with _sigint(lambda signum, frame: caught.append(signum)):
        yield
    if caught:
        raise KeyboardInterrupt


def _glibc_large_allocations() -> None:
    """Let glibc keep large blocks (mmap threshold 32 MiB, trim threshold 64 MiB): Dask's
    nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which fixes the mmap threshold
    at 128 KiB, so every array of a sweep's histories was mapped and unmapped afresh --
    writing a study case took twice as long (measured)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL("libc.so.6")
            libc.mallopt(-3, 32 * 1024 * 1024)  # M_MMAP_THRESHOLD
            libc.mallopt(-1, 64 * 1024 * 1024)  # M_TRIM_THRESHOLD
        except (OSError, AttributeError):  # pragma: no cover - not glibc
            pass


def _on_dask_worker(fn, *args):
    """Run ``fn`` on a Dask worker as in a local process: dask's synchronous scheduler as
    the default (else xarray, seeing the distributed scheduler, guards every netCDF write
    with a cluster-wide lock: 6x slower writes, measured) and glibc's default handling of
    large allocations (:func:`_glibc_large_allocations`)."""
    import dask

    single_threaded_blas()
    _glibc_large_allocations()
    with dask.config.set(scheduler="synchronous"):
        return fn(*args)


class DaskExecutor(SerialExecutor):
    """A running Dask distributed cluster (``distributed`` must be installed)."""

    name = "dask"

    def __init__(self, address: str, option: str = "--scheduler"):
        address = check_scheduler_address(address, option)
        from distributed import Client  # optional until a scheduler is asked for

        try:
            self.client = Client(address, set_as_default=False, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:  # refused, unreachable, or not a Dask scheduler
            raise CaseError(f"no Dask scheduler answered at {address} within {CONNECT_TIMEOUT_S:g} s ({exc}); "
                            "start one (`dask scheduler`) or check the address", key=option) from None
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))

    def map_unordered(self, fn, args):
        from distributed import as_completed

        futures = {}
        for i, a in enumerate(args):
            # pure=False: every piece runs (a rerun after a change must not be served from memory)
            futures[self.client.submit(_on_dask_worker, fn, *a, pure=False)] = i
        try:
            for f in as_completed(futures, loop=self.client.loop):  # this client, not a default one
                exc = f.exception()
                yield futures[f], exc if exc is not None else f.result()
        except KeyboardInterrupt:
            self.client.cancel(list(futures))
            raise

    def close(self) -> None:
        self.client.close()


#: Seconds to wait for a Dask scheduler to answer before giving up.
CONNECT_TIMEOUT_S = 5.0

#: Transports of Dask's distributed communication layer.
SCHEDULER_PROTOCOLS = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


def check_scheduler_address(address: str, option: str = "--scheduler") -> str:
    """``address`` as ``protocol://host:port`` (``host:port`` means tcp), refused with the
    expected form when malformed -- before any connection attempt."""
    text = str(address).strip()
    proto, sep, rest = text.rpartition("://")
    if not sep:
        proto, rest = "tcp", text
    host, colon, port = rest.rpartition(":")
    if proto not in SCHEDULER_PROTOCOLS:
        raise CaseError(f"{address!r}: unknown protocol {proto!r}; expected tcp://host:port (or one of "
                        f"{', '.join(SCHEDULER_PROTOCOLS)})", key=option)
    if proto != "inproc" and (not colon or not host or not port.isdigit() or not 0 < int(port) < 65536):
        raise CaseError(f"{address!r} is not a scheduler address; expected tcp://host:port with a port "
                        "1-65535, e.g. tcp://127.0.0.1:8786", key=option)
    return f"{proto}://{rest}"


def make_executor(workers: int | None = None, scheduler: str | None = None, option: str = "--scheduler"):
    """The executor asked for: a Dask scheduler address wins; else ``workers`` local
    processes (default all cores; 1 = this process)."""
    if scheduler:
        return DaskExecutor(scheduler, option)
    n = default_workers() if workers is None else workers
    return SerialExecutor() if n == 1 else ProcessExecutor(n)
