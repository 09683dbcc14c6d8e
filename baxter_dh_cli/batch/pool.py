"""``--jobs N``: batch tasks in worker processes that never outlive the batch.

A small pool of its own rather than concurrent.futures: each worker holds one pipe, takes one
task at a time and ignores SIGINT, so Ctrl-C reaches the parent alone, which then ends every
worker at once (SIGTERM, then SIGKILL) instead of waiting for the tasks still queued. Whatever
ends the batch (a result, an error, Ctrl-C), the workers are ended and reaped before the pool
returns; on Linux a worker also dies with its parent (``PR_SET_PDEATHSIG``) if the parent is
killed outright. A worker that dies fails only its own task. A worker that cannot be started
(``BlockingIOError`` under a process limit, too many open files) means fewer workers, and none
means the tasks run in this process: a note says so.
"""

from __future__ import annotations

import contextlib
import gc
import os
import signal
import sys
from collections import deque
from multiprocessing import connection, get_context

from baxter_dh_cli.source.xacro.limits import die_with_parent

_STOP = None


def cpu_count() -> int:
    """The CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


# --jobs not given: a worker per CPU once each would have this many files (below that, the
# workers' start costs more than they save), where workers are forked: on Linux. macOS and
# Windows convert in this process unless --jobs asks for workers.
AUTO_TASKS_PER_WORKER = 8


def auto_jobs(tasks: int) -> int:
    """The default of ``--jobs``: one worker per CPU for a batch of at least
    ``AUTO_TASKS_PER_WORKER`` files per CPU on Linux, else 1 (this process)."""
    n = cpu_count()
    if not sys.platform.startswith("linux") or n < 2 or tasks < AUTO_TASKS_PER_WORKER * n:
        return 1
    return n


def worker_count(jobs: int | None, tasks: int) -> int:
    """``--jobs`` (None: ``auto_jobs``) capped at the number of CPUs and of tasks (at least 1)."""
    if jobs is None:
        jobs = auto_jobs(tasks)
    return max(1, min(jobs, cpu_count(), tasks))


def _serve(conn, fn, parent: int) -> None:
    """A worker: tasks in, results out, until the pipe closes or says stop."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    # The parent's SIGTERM handler (raise SystemExit, to unwind) is inherited by the fork; here
    # it would be swallowed as a task's failure and the worker would wait to be killed. A worker
    # writes nothing and holds no temporary file: the parent's SIGTERM ends it on the spot.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # blocked by the parent around the fork
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    die_with_parent(parent)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            break
        if task is _STOP:
            break
        index, item = task
        try:
            result = (True, fn(item))
        except Exception as e:  # noqa: BLE001 - reported as that task's failure
            result = (False, f"{type(e).__name__}: {e}")
        try:
            conn.send((index, result))
        except Exception as e:  # e.g. a result that cannot be pickled
            conn.send((index, (False, f"{type(e).__name__}: {e}")))
    os._exit(0)


class _Worker:
    def __init__(self, process, conn):
        self.process, self.conn, self.task = process, conn, None


class Pool:
    """Up to ``jobs`` workers running ``fn`` for ``tasks`` tasks; a context manager: its exit
    ends every worker, whatever ended the batch.

    ``note(text)`` says when fewer workers than asked for could be started. ``prepare()``, if
    given, runs here before the workers are forked (only when there are workers): what it
    imports, every worker has without importing it again.
    """

    def __init__(self, fn, jobs: int | None, tasks: int, note=None, prepare=None):
        self.fn, self.n, self.note, self.prepare = fn, worker_count(jobs, tasks), note, prepare
        self.workers: list[_Worker] = []

    def __enter__(self):
        if self.n > 1 and self.prepare is not None:
            self.prepare()
        self.workers = _start(self.fn, self.n, self.note)
        return self

    def __exit__(self, *exc):
        _stop(self.workers)
        return False

    def map(self, items: list, done=None) -> list:
        """``[(True, fn(item)) for item in items]``; a task that raised, or whose worker died,
        gives ``(False, message)`` instead. ``done(index)`` is called as each task ends."""
        fn, workers = self.fn, self.workers
        results: list = [None] * len(items)
        pending = deque(enumerate(items))
        busy: list[_Worker] = []
        frozen = False
        while pending or busy:
            for w in workers:
                if w.task is None and pending:
                    w.task = pending.popleft()
                    w.conn.send(w.task)
                    busy.append(w)
            if not busy:  # no worker (left): the rest here, one by one
                index, item = pending.popleft()
                results[index] = _call(fn, item)
                if not frozen:
                    # The first task imported yourdfpy (trimesh, scipy: ~10^6 objects): kept out
                    # of the collector's passes from now on, which otherwise walk all of them
                    # again every few files (a few ms a file in a long batch).
                    gc.freeze()
                    frozen = True
                if done:
                    done(index)
                continue
            ready = connection.wait([w.conn for w in busy] + [w.process.sentinel for w in busy])
            for w in list(busy):
                if w.conn in ready or w.process.sentinel in ready:
                    index, result = _collect(w)
                    results[index] = result
                    busy.remove(w)
                    if not w.process.is_alive():
                        workers.remove(w)
                    if done:
                        done(index)
        return results


def run(fn, items: list, jobs: int | None, done=None, note=None, prepare=None) -> list:
    """``Pool(fn, jobs, len(items), note, prepare).map(items, done)``, the workers ended on return."""
    with Pool(fn, jobs, len(items), note, prepare) as pool:
        return pool.map(items, done)


def _call(fn, item):
    try:
        return (True, fn(item))
    except Exception as e:  # noqa: BLE001 - that task's failure, as in a worker
        return (False, f"{type(e).__name__}: {e}")


def _collect(w: _Worker):
    """(index, result) of a worker's task: its answer, or a failure if it died without one."""
    index = w.task[0]
    w.task = None
    try:
        if w.conn.poll():
            got, result = w.conn.recv()
            if got == index:
                return index, result
    except (EOFError, OSError):
        pass
    w.process.join(timeout=1)
    code = w.process.exitcode
    how = f"killed by signal {-code}" if code is not None and code < 0 else f"exit code {code}"
    w.conn.close()
    w.process.terminate()
    return index, (False, f"the worker process died ({how})")


def _start(fn, n: int, note) -> list[_Worker]:
    if n <= 1:
        return []
    ctx = get_context("fork") if sys.platform != "win32" else get_context()
    workers: list[_Worker] = []
    error = None
    # The objects the parent holds (the imported modules) stay shared with the workers: without
    # this, the collector's first pass in each worker touches every one and copies its page.
    gc.freeze()
    for _ in range(n):
        try:
            parent_end, child_end = ctx.Pipe()
        except OSError as e:
            error = e
            break
        process = ctx.Process(target=_serve, args=(child_end, fn, os.getpid()), daemon=True)
        try:
            with _sigint_blocked():  # a Ctrl-C now is the parent's, not a half-started worker's
                process.start()
        except OSError as e:  # BlockingIOError under a process limit, ENOMEM
            error = e
            parent_end.close()
            child_end.close()
            break
        child_end.close()
        workers.append(_Worker(process, parent_end))
    if error is not None and note is not None:
        reason = error.strerror or str(error)
        if len(workers) > 1:
            note(f"--jobs: started {len(workers)} of {n} worker processes ({reason}); going on with those")
        else:
            note(f"--jobs: could not start {n} worker processes ({reason}); converting in this process")
    if len(workers) == 1:  # one worker is no faster than this process
        _stop(workers)
        return []
    return workers


@contextlib.contextmanager
def _sigint_blocked():
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _stop(workers: list[_Worker], grace: float = 2.0) -> None:
    """End every worker and reap it: at once, whatever task it is on.

    Every worker is sent SIGTERM before any is waited for, and they are waited for together
    (one ``grace`` for all, not one per worker); those still alive then are killed together.
    """
    import time

    for w in workers:
        if w.process.is_alive():
            w.process.terminate()
    deadline = time.monotonic() + grace
    alive = [w for w in workers if w.process.is_alive()]
    while alive:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        connection.wait([w.process.sentinel for w in alive], timeout=left)
        alive = [w for w in alive if w.process.is_alive()]
    for w in alive:
        w.process.kill()
    for w in workers:
        w.process.join()
        try:
            w.conn.close()
        except OSError:
            pass
    workers.clear()
