"""Load a pickle admitting only the numpy array and builtin types the release format needs.

A pickle can name any importable callable and call it while loading (os.system included);
`find_class` is where it names them, so it is where everything outside the short list below
is refused, before anything of the pickle's choosing has run.
"""

from __future__ import annotations

import io
import pickle
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from langbench.errors import LangbenchError
from langbench.files import read_regular

MAX_PICKLE_BYTES = 2 << 30  # a bound, not a size: the release's files are under 1 MB each

ALLOWED: frozenset[tuple[str, str]] = frozenset({
    # numpy arrays: the array-rebuilding function, the array type, its dtype (numpy 1 and numpy 2 spellings)
    ("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy", "ndarray"), ("numpy", "dtype"),
    ("numpy.core.numeric", "_frombuffer"), ("numpy._core.numeric", "_frombuffer"),  # arrays in protocol 5
    # numpy scalars such as numpy.float64(0.3)
    ("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"),
    # containers without an opcode of their own, and the bytes shim of protocol-2 pickles
    ("builtins", "set"), ("builtins", "frozenset"), ("_codecs", "encode"),
    ("__builtin__", "set"), ("__builtin__", "frozenset"),  # protocol 2 spells builtins the Python 2 way
})


MAX_DEPTH = 64  # containers within containers; a release episode nests about six deep
MAX_ITEMS = 2_000_000  # items counted per reference; a release file of 100 episodes holds about 12,000


class UnsafePickleError(LangbenchError):
    """A pickle that names something outside the admitted types; nothing it names has been called."""


class _RestrictedUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in ALLOWED:
            raise UnsafePickleError(f"refused to load: the pickle names {module}.{name}, not a numpy or builtin data type")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # numpy 2 warns on the numpy.core spelling
            return super().find_class(module, name)

    def persistent_load(self, pid: Any) -> Any:
        raise UnsafePickleError("refused to load: the pickle uses persistent ids")


def check_shape(data: Any, where: Path) -> None:
    """Refuse data that refers to itself, nests deeper than MAX_DEPTH, or holds more than MAX_ITEMS items counted per reference.

    A few hundred bytes of pickle can build `L = [L] * 10` thirty times over: small in memory, but
    10**30 items to anything that walks it (a converter, a repr in an error message). Each distinct
    container is visited once and its size per reference summed from its children's, so the check costs
    the distinct containers and their items, whatever the data expands to.
    """
    size: dict[int, int] = {}  # id -> items at and below it, counted per reference
    depth: dict[int, int] = {}  # id -> levels of containers at and below it
    on_path: set[int] = set()
    stack: list[tuple[Any, bool]] = [(data, False)]
    while stack:
        value, finished = stack.pop()
        key = id(value)
        if finished:
            children = [child for child in _children(value) if _is_container(child)]
            size[key] = (value.size if isinstance(value, np.ndarray) else len(value)) + sum(size[id(c)] for c in children)
            depth[key] = 1 + max((depth[id(c)] for c in children), default=0)
            on_path.discard(key)
            if size[key] > MAX_ITEMS:
                raise LangbenchError(f"refused: the data holds more than {MAX_ITEMS:,} items counted per reference "
                                     "(shared references repeated over and over)", where)
            if depth[key] > MAX_DEPTH:
                raise LangbenchError(f"refused: the data nests deeper than {MAX_DEPTH} levels", where)
            continue
        if key in size:
            continue
        if key in on_path:
            raise LangbenchError("refused: the data contains itself (a reference cycle)", where)
        on_path.add(key)
        stack.append((value, True))
        stack.extend((child, False) for child in _children(value) if _is_container(child) and id(child) not in size)


def _children(value: Any) -> Any:
    return value.values() if isinstance(value, dict) else value.flat if isinstance(value, np.ndarray) else value


def _is_container(value: Any) -> bool:
    """Whether the walk goes into `value`: builtin containers and numpy arrays of Python objects (keys are hashable leaves)."""
    return isinstance(value, (dict, list, tuple, set, frozenset)) or (isinstance(value, np.ndarray) and value.dtype == object)


def safe_load(path: Path) -> Any:
    """The unpickled data, its shape bounded; UnsafePickleError for a forbidden type, LangbenchError for anything unreadable."""
    try:
        data = read_regular(path, MAX_PICKLE_BYTES)
    except OSError as exc:
        raise LangbenchError(f"cannot read ({exc.strerror})", path) from None
    try:
        loaded = _RestrictedUnpickler(io.BytesIO(data)).load()
    except UnsafePickleError as exc:
        raise UnsafePickleError(exc.message, path) from None
    except Exception as exc:  # noqa: BLE001 - whatever a hostile pickle makes the unpickler raise is "unreadable"
        raise LangbenchError(f"not a readable pickle ({type(exc).__name__}: {str(exc)[:200]})", path) from None
    check_shape(loaded, path)
    return loaded
