r"""Where numba caches vdcpin's kernels, and a line on stderr while it compiles them.

numba's default on-disk cache (``cache=True``) sits beside the code, in ``__pycache__``: a
second clone, a reinstall or a new venv compiles every kernel again (about a minute of CPU). The
kernels of the files given to :func:`cache_by_content` are cached instead in one directory per
user (:func:`cache_dir`), under the SHA-256 of their source file's content, not its path: any
copy of the same file, in another clone or another ``site-packages``, loads what a first one
compiled, and an edited file compiles anew. numba still checks the rest, as for its own cache:
its version, the function's bytecode, the signature and the CPU.

While numba compiles one of those kernels (a cache miss, not a load), the first compile of
each module prints one line on stderr, so that a first run says why it waits.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
from pathlib import Path

import numba
from numba.core import caching, event
from numba.misc.appdirs import AppDirs

#: Source files (resolved) whose kernels :class:`ContentCacheLocator` caches.
_SOURCES: set[Path] = set()


def cache_dir() -> Path:
    """The directory of the compiled kernels: ``$NUMBA_CACHE_DIR/vdcpin`` if that is set, else
    the user's cache directory (``$XDG_CACHE_HOME/vdcpin``, by default ``~/.cache/vdcpin``),
    one subdirectory per numba version (``numba-X.Y.Z``)."""
    explicit = os.environ.get("NUMBA_CACHE_DIR")
    root = Path(explicit) / "vdcpin" if explicit else Path(AppDirs("vdcpin", False).user_cache_dir)
    return root / f"numba-{numba.__version__}"


@functools.cache
def _content_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _registered(py_file: str) -> Path | None:
    path = Path(py_file).resolve()
    return path if path in _SOURCES else None


class ContentCacheLocator(caching._CacheLocator):
    """numba's cache locator for the files of :func:`cache_by_content`: the cache of a file is
    ``cache_dir() / "<module>-<content hash>"``, its freshness stamp the content hash
    (numba's own locators key the directory on the file's path)."""

    def __init__(self, py_func, py_file: Path) -> None:
        self._lineno = py_func.__code__.co_firstlineno
        self._stamp = _content_hash(py_file)
        self._path = cache_dir() / f"{py_file.stem}-{self._stamp[:16]}"

    def get_cache_path(self) -> str:
        return str(self._path)

    def get_source_stamp(self) -> str:
        return self._stamp

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file: str) -> ContentCacheLocator | None:
        path = _registered(py_file)
        if path is None:
            return None  # not one of ours: numba's next locator
        locator = cls(py_func, path)
        try:
            locator.ensure_cache_path()
        except OSError:  # no writable cache directory: numba's own locators
            return None
        return locator


class _CompileNotice(event.Listener):
    """Prints one line on stderr at the first compile of each registered module."""

    def __init__(self) -> None:
        self._told: set[str] = set()

    def on_start(self, ev: event.Event) -> None:
        # every compile in the process comes here, other libraries' too: never raise
        func = getattr(ev.data.get("dispatcher"), "py_func", None)
        code = getattr(func, "__code__", None)
        module = getattr(func, "__module__", None)
        if code is None or module in self._told or _registered(code.co_filename) is None:
            return
        self._told.add(module)
        print(
            f"vdcpin: compiling the numba kernels of {module} (once; cached in {cache_dir()})",
            file=sys.stderr,
            flush=True,
        )

    def on_end(self, ev: event.Event) -> None:
        pass


@functools.cache
def _install() -> None:
    caching.CacheImpl._locator_classes.insert(0, ContentCacheLocator)
    event.register("numba:compile", _CompileNotice())


def cache_by_content(source: str | os.PathLike) -> None:
    """Cache the numba kernels of the Python file ``source`` by content in :func:`cache_dir`,
    and say on stderr when numba compiles them. Call it in that file before its first kernel
    is decorated: numba picks a kernel's cache when it decorates it."""
    _install()
    _SOURCES.add(Path(source).resolve())
