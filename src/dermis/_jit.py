"""Numba kernels that cost nothing until they run, and that run where nothing is writable.

:func:`jit` replaces ``@numba.njit(cache=True, ...)`` in dermis's modules. It keeps two promises
the plain decorator breaks:

* **Import stays cheap.** Numba (about 0.2 s to import, more to set up its compiler) loads on the
  first call of any kernel, not when a module that defines one is imported; commands that never
  run a kernel (``dermis --help``, ``dermis profile list``) never pay for it.
* **No writable folder is needed.** Numba caches compiled code next to the source (``__pycache__``)
  or else under the user's cache folder (``$HOME/.cache``); with neither writable, as for a
  non-root user without a home on a read-only installation, ``cache=True`` fails for every
  function. Then kernels cache in a private folder under the system's temporary folder (one per
  user, mode 0700, refused if another user owns it), and if that cannot be made either they
  compile in memory on every run (slower, same results). ``NUMBA_CACHE_DIR`` still takes
  precedence when the user sets it.

A kernel may also have a NumPy version (``numpy_version``) and a measure of its work (``work``,
from the arguments' sizes): calls whose work is at most :data:`SMALL_WORK` run the NumPy version
and never start Numba, which is what keeps a small command-line bake well under a second.

On first use every kernel registered so far becomes a Numba dispatcher and replaces its placeholder
in the module that defines it, so that kernels calling kernels (Numba resolves such calls through
the module's globals when it compiles) see dispatchers. Kernels with a NumPy version keep their
placeholder there (Python callers must keep choosing by size), so no other kernel may call them.
"""

from __future__ import annotations

import os
import stat
import tempfile
import threading

#: Largest work (each kernel's own measure, about its innermost loop iterations) done by a kernel's
#: NumPy version instead of Numba: at most a few tens of milliseconds of NumPy, against about
#: 0.5 s to start Numba. The 256 x 256 bakes of Gaussian sums stay entirely in NumPy; larger
#: ones run their wider loops in Numba.
SMALL_WORK = 1 << 21

#: Kernels defined but not yet handed to Numba: (placeholder, options).
_PENDING: list[tuple[_Kernel, dict]] = []

_LOCK = threading.RLock()

#: The Numba module once it has been imported and configured, else None.
_numba = None


class _Kernel:
    """Placeholder for a Numba kernel: compiles (or loads from the cache) on the first call."""

    def __init__(self, function, numpy_version=None, work=None):
        self.py_func = function
        self.numpy_version = numpy_version
        self.work = work
        self.dispatcher = None
        self.__name__ = function.__name__
        self.__qualname__ = function.__qualname__
        self.__doc__ = function.__doc__
        self.__module__ = function.__module__
        self.__wrapped__ = function

    def __call__(self, *args, **kwargs):
        if self.numpy_version is not None and self.work(*args, **kwargs) <= SMALL_WORK:
            return self.numpy_version(*args, **kwargs)
        if self.dispatcher is None:
            _materialise()
        return self.dispatcher(*args, **kwargs)

    def __repr__(self) -> str:
        return f"<dermis kernel {self.__module__}.{self.__qualname__}>"


def jit(numpy_version=None, work=None, **options):
    """Decorator: ``numba.njit(cache=True, **options)``, applied on the first call of any kernel.

    Parameters
    ----------
    numpy_version : callable, optional
        The same computation in NumPy, taking the same arguments, for small calls.
    work : callable, optional
        ``work(*args)`` -> int, the call's amount of work; required with ``numpy_version``.
    **options
        Numba compilation options (``nogil``, ``fastmath``, ``parallel``, ``inline``, ...);
        ``cache`` is decided here (see the module notes).
    """
    if (numpy_version is None) != (work is None):
        raise TypeError("numpy_version and work go together")

    def decorate(function):
        placeholder = _Kernel(function, numpy_version, work)
        with _LOCK:
            if _numba is None:
                _PENDING.append((placeholder, options))
            else:
                _compile(placeholder, options)
        return placeholder

    return decorate


def _private_cache_folder() -> str | None:
    """A cache folder under the temporary folder that only this user can write, or None."""
    uid = os.getuid() if hasattr(os, "getuid") else 0
    folder = os.path.join(tempfile.gettempdir(), f"dermis-numba-cache-{uid}")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
        info = os.lstat(folder)
        # Compiled code from this folder is executed: never trust one another user could write to.
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != uid or info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            return None
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return None
    return folder


def _njit(function, options: dict):
    """``numba.njit`` with the best cache available (see the module notes)."""
    import numba  # already imported by _materialise: a dictionary look-up

    try:
        return numba.njit(cache=True, **options)(function)
    except RuntimeError as error:
        if "no locator available" not in str(error):
            raise
    if not numba.config.CACHE_DIR:
        folder = _private_cache_folder()
        if folder is not None:
            numba.config.CACHE_DIR = folder  # read by Numba's user-provided cache locator
            try:
                return numba.njit(cache=True, **options)(function)
            except RuntimeError as error:
                if "no locator available" not in str(error):
                    raise
    return numba.njit(cache=False, **options)(function)


def _compile(placeholder: _Kernel, options: dict) -> None:
    dispatcher = _njit(placeholder.py_func, options)
    placeholder.dispatcher = dispatcher
    namespace = placeholder.py_func.__globals__
    if placeholder.numpy_version is None and namespace.get(placeholder.__name__) is placeholder:
        namespace[placeholder.__name__] = dispatcher


def _materialise() -> None:
    """Import Numba and turn every pending placeholder into a dispatcher."""
    global _numba
    with _LOCK:
        if _numba is None:
            import numba

            _numba = numba
        while _PENDING:
            _compile(*_PENDING.pop(0))
