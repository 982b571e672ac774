"""Long work in a worker thread with a progress fraction and a cancel (bpy-free).

The work is a callable work(progress) -> result, where progress(fraction) returns False once
cancel() was called (the native library then stops and raises Cancelled). The thread never
touches bpy: the UI polls `fraction`, `done`, `result` and `error` from a modal timer.
In Blender's background mode there is no event loop, so operators call run_sync instead.
"""
import threading
import time


class Job:
    def __init__(self, work, name="job"):
        self.name = name
        self._work = work
        self._lock = threading.Lock()
        self._fraction = 0.0
        self._cancel = threading.Event()
        self._done = threading.Event()
        self.result = None
        self.error = None
        self.started = None
        self.finished = None
        self._thread = None

    # progress callback given to the work: thread-safe, returns False to cancel
    def progress(self, fraction):
        try:
            f = float(fraction)
        except (TypeError, ValueError):
            f = 0.0
        with self._lock:
            self._fraction = min(max(f, self._fraction), 1.0)
        return not self._cancel.is_set()

    def _run(self):
        try:
            self.result = self._work(self.progress)
        except BaseException as e:  # reported to the UI thread, never raised in the worker
            self.error = e
        finally:
            self.finished = time.monotonic()
            self._done.set()

    def start(self):
        if self._thread is not None:
            raise RuntimeError("job already started")
        self.started = time.monotonic()
        self._thread = threading.Thread(target=self._run, name="prefiltered_ibl:" + self.name, daemon=True)
        self._thread.start()
        return self

    def run_sync(self):
        """Run in the calling thread; returns the result or raises the work's error."""
        self.started = time.monotonic()
        self._run()
        if self.error is not None:
            raise self.error
        return self.result

    def cancel(self):
        self._cancel.set()

    @property
    def cancelled(self):
        return self._cancel.is_set()

    @property
    def fraction(self):
        with self._lock:
            return self._fraction

    @property
    def done(self):
        return self._done.is_set()

    def wait(self, timeout=None):
        return self._done.wait(timeout)


class StagedProgress:
    """Maps the progress of stage i of k onto [i/k, (i+1)/k] of one overall callback."""

    def __init__(self, progress, weights):
        self._progress = progress
        total = float(sum(weights)) or 1.0
        self._starts = []
        acc = 0.0
        for w in weights:
            self._starts.append((acc / total, w / total))
            acc += w

    def stage(self, i):
        start, width = self._starts[i]

        def cb(fraction):
            try:
                f = min(max(float(fraction), 0.0), 1.0)
            except (TypeError, ValueError):
                f = 0.0
            return self._progress(start + width * f)
        return cb
