"""Long computations off the UI thread, with progress and cancel.

One worker thread runs jobs one after another (Numba's parallel kernels
are not run from two threads at once).  The engine's kernels release the
GIL (``nogil=True``), so the UI thread keeps repainting and handling input
while a kernel runs.

Cancel is cooperative and immediate for the UI: :meth:`Runner.cancel`
marks the job, the UI is told at once (signal ``cancelled``), and every
later signal of that job is dropped; the job itself stops at its next
progress report (between render stages, or between chunks of points of a
field), which raises :class:`~.model.Cancelled` inside it.
"""

import itertools
import threading
import traceback
from concurrent.futures import ThreadPoolExecutor

from PySide6 import QtCore

from lightbuffer_viz.errors import LbvizError

from .model import Cancelled


class Runner(QtCore.QObject):
    """Runs ``fn(progress)`` jobs on one worker thread; results come back as Qt signals.

    Signals (all carry the job id first):

    - ``progress(id, fraction, stage)``
    - ``finished(id, result)``
    - ``failed(id, message, details)`` — ``message`` is one line for a dialog, ``details`` the traceback
    - ``cancelled(id)`` — emitted by :meth:`cancel`, on the UI thread
    """

    progress = QtCore.Signal(int, float, str)
    finished = QtCore.Signal(int, object)
    failed = QtCore.Signal(int, str, str)
    cancelled = QtCore.Signal(int)

    def __init__(self, parent=None):
        super().__init__(parent)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="lbviz-worker")
        self._ids = itertools.count(1)
        self._cancel = {}  # job id -> threading.Event
        self._lock = threading.Lock()
        #: job id -> fraction of its work done when a cancel stopped it (for tests and the curious)
        self.stopped_at = {}

    def submit(self, fn):
        """Queue ``fn(progress)``; returns the job id.  ``progress(fraction, stage)`` may raise Cancelled."""
        job = next(self._ids)
        flag = threading.Event()
        with self._lock:
            self._cancel[job] = flag

        def progress(fraction, stage):
            if flag.is_set():
                self.stopped_at[job] = float(fraction)
                raise Cancelled
            self.progress.emit(job, float(fraction), str(stage))

        self._pool.submit(self._run, job, fn, progress, flag)
        return job

    def _run(self, job, fn, progress, flag):
        try:
            if flag.is_set():
                return
            result = fn(progress)
            if not flag.is_set():
                self.finished.emit(job, result)
        except Cancelled:
            pass
        except Exception as e:  # shown in a dialog; the UI stays up
            if not flag.is_set():
                message = str(e) if isinstance(e, LbvizError) else f"{type(e).__name__}: {e}"
                self.failed.emit(job, message, traceback.format_exc())
        finally:
            with self._lock:
                self._cancel.pop(job, None)

    def cancel(self, job):
        """Cancel job ``job`` (queued or running); the UI hears ``cancelled`` now."""
        with self._lock:
            flag = self._cancel.get(job)
        if flag is not None and not flag.is_set():
            flag.set()
            self.cancelled.emit(job)

    def busy(self):
        """True while some job is queued or running (cancelled ones included, until they stop)."""
        with self._lock:
            return bool(self._cancel)

    def shutdown(self, wait=True):
        """Cancel everything and stop the thread (on closing the window)."""
        with self._lock:
            flags = list(self._cancel.values())
        for f in flags:
            f.set()
        self._pool.shutdown(wait=wait, cancel_futures=True)
