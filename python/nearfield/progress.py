"""Progress of the library's long calls (simulate, convert, project_rays, photon tracing) in
Python: the handler the library reports to, and tqdm bars for it.

    >>> from nearfield.progress import bars
    >>> with bars():                       # one tqdm bar per call, closed at its end
    ...     nf.convert("acq/manifest.json", "disk.nfl")

The library reports at most 10 times a second and once at the end of each call
(progress.h); without a handler (the default) it reports nothing.
"""
from __future__ import annotations

import threading
from typing import Any, Callable, Optional

from . import _nearfield

Handler = Callable[[_nearfield.ProgressReport], object]

_lock = threading.Lock()
_current: Optional[Handler] = None


def set_progress_handler(handler: Optional[Handler]) -> Optional[Handler]:
    """Install `handler` (called with a ProgressReport; None: no reports) and return the
    one it replaces."""
    global _current
    with _lock:
        _nearfield.set_progress_handler(handler)  # first: a refused handler is not remembered
        previous, _current = _current, handler
    return previous


def progress_handler() -> Optional[Handler]:
    """The handler installed now (None: none)."""
    return _current


class bars:
    """A context manager that shows each long call as a tqdm bar (tqdm.auto: a widget in a
    notebook, text elsewhere); keyword arguments go to tqdm (file=, mininterval=, ...).
    The handler it replaces is put back on exit."""

    def __init__(self, **tqdm_kwargs: Any) -> None:
        try:
            from tqdm.auto import tqdm
        except ImportError as e:  # tqdm is optional: the package itself needs numpy only
            raise ImportError("nearfield.progress.bars needs tqdm (pip install tqdm)") from e
        self._tqdm = tqdm
        self._kwargs = tqdm_kwargs
        self._bars: dict[str, Any] = {}
        self._lock = threading.Lock()
        self._previous: Optional[Handler] = None

    def _report(self, r: _nearfield.ProgressReport) -> None:
        with self._lock:
            bar = self._bars.get(r.what)
            if bar is None:
                bar = self._tqdm(total=r.total, desc=r.what, unit=r.unit, unit_scale=False,
                                 **self._kwargs)
                self._bars[r.what] = bar
            bar.update(r.done - bar.n)
            if r.final:
                bar.close()
                del self._bars[r.what]

    def __enter__(self) -> "bars":
        self._previous = set_progress_handler(self._report)
        return self

    def __exit__(self, *exc: object) -> None:
        set_progress_handler(self._previous)
        with self._lock:
            for bar in self._bars.values():
                bar.close()
            self._bars.clear()
