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

from langbench.errors import LangbenchError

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


def safe_load(path: Path) -> Any:
    """The unpickled data; UnsafePickleError for a forbidden type, LangbenchError for anything unreadable."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise LangbenchError(f"cannot read ({exc.strerror})", path) from None
    try:
        return _RestrictedUnpickler(io.BytesIO(data)).load()
    except UnsafePickleError as exc:
        raise UnsafePickleError(exc.message, path) from None
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError, IndexError, KeyError) as exc:
        raise LangbenchError(f"not a readable pickle ({type(exc).__name__}: {exc})", path) from None
