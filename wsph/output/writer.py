"""The output writer thread: a run's files written beside its steps, in the order they were asked for.

    w = OutputWriter()
    w.submit(folder.append_log, record)     # returns at once
    w.drain()                                # every job so far done (checkpoint, end of run)
    w.close()

Jobs run one at a time, in submission order, on one thread, so one file's writes never race.
The first job that raises stops the writer: later jobs are dropped (nothing more is written after
a failure, as with a write on the calling thread) and the exception is raised again on the
calling thread by the next ``submit``, ``check``, ``drain`` or ``close``, so that it is an error of
the run (an ``OSError`` becomes the run's ``OutputError``), never swallowed.
"""
from __future__ import annotations

import queue
import threading

__all__ = ["OutputWriter"]


class OutputWriter:
    """One writer thread and its queue of jobs (callables with their arguments)."""

    def __init__(self, name: str = "wsph-output-writer"):
        self._jobs: queue.Queue = queue.Queue()
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._work, name=name, daemon=True)
        self._thread.start()

    def _work(self) -> None:
        while True:
            job = self._jobs.get()
            try:
                if job is None:
                    return
                if self.error is None:
                    fn, args = job
                    fn(*args)
            except BaseException as e:  # kept for the calling thread
                self.error = e
            finally:
                self._jobs.task_done()

    def submit(self, fn, *args) -> None:
        """Queue ``fn(*args)``; raises the error of an earlier job first."""
        self.check()
        if not self._thread.is_alive():
            raise RuntimeError("the output writer is closed")
        self._jobs.put((fn, args))

    def check(self) -> None:
        """Raise the first error of a job, if one failed."""
        if self.error is not None:
            raise self.error

    def drain(self) -> None:
        """Wait until every job so far is done; raise the error of one that failed."""
        self._jobs.join()
        self.check()

    def close(self, raise_error: bool = True) -> None:
        """Finish the queued jobs and end the thread; ``raise_error``: raise a job's error."""
        if self._thread.is_alive():
            self._jobs.put(None)
            self._thread.join()
        if raise_error:
            self.check()

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()
