"""Optional numba compilation shared by every kernel that has a compiled loop.

Numba is a core dependency, but ctdkit also runs without it.  Each compiled
kernel keeps its plain-Python twin (the same function, uncompiled), which the
tests compare against.  ``CTDKIT_DISABLE_NUMBA=1`` turns compilation off.

:func:`njit` does not import numba: it returns a :class:`LazyKernel` that
imports numba and compiles at its first call, so ``import ctdkit`` (and every
module that defines a compiled kernel) stays free of numba's ~0.15 s import.
Whether numba *can* be used is decided without importing it
(:func:`numba_available`, a module lookup).
"""

from __future__ import annotations

import importlib.util
import os
import threading
from collections.abc import Callable
from typing import Any

__all__ = ["NUMBA_DISABLED", "LazyKernel", "import_numba", "jit", "njit", "numba_available"]

#: True when the environment variable ``CTDKIT_DISABLE_NUMBA`` is set (to anything but 0).
NUMBA_DISABLED = os.environ.get("CTDKIT_DISABLE_NUMBA", "") not in ("", "0")


def numba_available() -> bool:
    """True when numba is installed and not disabled (found without importing it)."""
    return not NUMBA_DISABLED and importlib.util.find_spec("numba") is not None


def import_numba() -> Any:
    """The numba module, or None when numba is not installed or is disabled (imports it)."""
    if not numba_available():
        return None
    import numba

    return numba


#: Former private name of :func:`import_numba` (``ctdkit.esc._kernel`` still uses it).
_numba = import_numba


#: Held while a :class:`LazyKernel` makes its dispatcher (first calls from several threads).
_COMPILE_LOCK = threading.RLock()


class LazyKernel:
    """``func`` compiled with ``numba.njit(cache=True, nogil=True)`` at its first call.

    Call it like ``func``.  The compiled dispatcher is made (numba imported,
    the cache read or the function compiled) on the first call and reused after.
    The uncompiled source stays reachable as :attr:`py_func`.
    """

    __slots__ = ("_compiled", "py_func")

    def __init__(self, func: Callable[..., Any]) -> None:
        self.py_func = func
        self._compiled: Callable[..., Any] | None = None

    def compiled(self) -> Callable[..., Any]:
        """The numba dispatcher (compiles on first use, once: threads wait for it)."""
        with _COMPILE_LOCK:  # two threads of a batch must not make two dispatchers
            if self._compiled is None:
                self._compiled = import_numba().njit(cache=True, nogil=True)(self.py_func)
        return self._compiled

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return (self._compiled or self.compiled())(*args, **kwargs)

    def __repr__(self) -> str:
        return f"<LazyKernel {self.py_func.__qualname__}>"


def njit(func: Callable[..., Any]) -> LazyKernel | None:
    """``func`` to be compiled by numba at its first call, or None without numba.

    None means numba is not installed or is disabled: callers then run ``func``
    itself (or a numpy equivalent).  A compiled kernel cannot be called from
    another compiled function; use :func:`jit` for that.
    """
    return LazyKernel(func) if numba_available() else None


def jit(func: Callable[..., Any], *, inline: bool = False) -> Callable[..., Any]:
    """Decorator: ``func`` compiled with numba now when available and enabled, else ``func``.

    Unlike :func:`njit` this imports numba at decoration: compiled helpers
    made here can be called from other compiled functions; ``inline=True``
    inlines them there (a call that passes arrays can cost more than the work).
    The uncompiled source stays reachable as ``.py_func`` on a compiled function.
    """
    numba = import_numba()
    if numba is None:
        return func
    options = {"inline": "always"} if inline else {}
    return numba.njit(cache=True, nogil=True, **options)(func)
