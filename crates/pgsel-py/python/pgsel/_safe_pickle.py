"""Load grasp detectors' ``.npz`` files (Contact-GraspNet's dicts of arrays keyed by
segment id) without running pickled code.

``numpy.load(path, allow_pickle=True)`` would unpickle object members with the full
unpickler, which can call any importable function. :func:`load_npz` reads numeric
members with ``numpy.load(path, allow_pickle=False)`` and object members with an
unpickler whose ``find_class`` allows only the globals numpy's own pickles of arrays
and scalars name, as pgsel-core's Rust reader (``io::pickle``) does:

- ``numpy._core.multiarray._reconstruct`` / ``numpy.core.multiarray._reconstruct``
  (numpy 2.x / 1.x), only as ``_reconstruct(numpy.ndarray, (0,), typecode)``;
- ``numpy(._core|.core).multiarray.scalar`` (numpy scalars such as dict keys);
- ``numpy(._core|.core).numeric._frombuffer`` (arrays in protocol 5);
- ``numpy.ndarray``, only as ``_reconstruct``'s first argument (it cannot be called);
- ``numpy.dtype``;
- ``_codecs.encode``, only with the ``'latin1'`` codec (protocol 2's bytes).

Anything else raises :class:`pickle.UnpicklingError` naming the global, prefixed by
the member: ``member 'scores': pickle global 'os.system' is not allowed (only numpy
array and scalar reconstruction is)``. Persistent ids are refused too. The numpy 1.x
names resolve to numpy 2.x's functions without importing the deprecated
``numpy.core``.
"""

from __future__ import annotations

import os
import pickle
import zipfile
from typing import Any, BinaryIO

import numpy as np
from numpy.lib import format as npformat

try:
    from numpy._core import multiarray as _multiarray
    from numpy._core import numeric as _numeric
except ImportError:  # numpy 1.x
    from numpy.core import multiarray as _multiarray  # type: ignore[no-redef]
    from numpy.core import numeric as _numeric  # type: ignore[no-redef]

__all__ = ["load_npz", "SafeUnpickler"]


class _NdarrayClass:
    """What ``numpy.ndarray`` unpickles as: a token only ``_reconstruct`` accepts, so a
    pickle cannot call ``ndarray(shape)`` or instantiate it with NEWOBJ."""

    def __repr__(self) -> str:
        return "numpy.ndarray (as a _reconstruct argument only)"


_NDARRAY = _NdarrayClass()


def _reconstruct(subtype: object, shape: object, typecode: object) -> np.ndarray:
    if subtype is not _NDARRAY or tuple(shape) != (0,):  # type: ignore[arg-type]
        raise pickle.UnpicklingError(
            f"_reconstruct({subtype!r}, {shape!r}, ...) is not allowed "
            "(only _reconstruct(numpy.ndarray, (0,), ...) is)"
        )
    return _multiarray._reconstruct(np.ndarray, (0,), typecode)


def _latin1_encode(text: object, encoding: object = "utf-8") -> bytes:
    if not isinstance(text, str) or encoding not in ("latin1", "latin-1"):
        raise pickle.UnpicklingError(
            f"_codecs.encode with codec {encoding!r} is not allowed (only 'latin1' is)"
        )
    return text.encode("latin1")


_ALLOWED: dict[tuple[str, str], Any] = {
    ("numpy", "ndarray"): _NDARRAY,
    ("numpy", "dtype"): np.dtype,
    ("_codecs", "encode"): _latin1_encode,
}
for _core in ("numpy._core", "numpy.core"):
    _ALLOWED[(f"{_core}.multiarray", "_reconstruct")] = _reconstruct
    _ALLOWED[(f"{_core}.multiarray", "scalar")] = _multiarray.scalar
    _ALLOWED[(f"{_core}.numeric", "_frombuffer")] = _numeric._frombuffer


class SafeUnpickler(pickle.Unpickler):
    """A :class:`pickle.Unpickler` that resolves only the allow-listed numpy globals."""

    def find_class(self, module: str, name: str) -> Any:
        try:
            return _ALLOWED[(module, name)]
        except KeyError:
            raise pickle.UnpicklingError(
                f"pickle global '{module}.{name}' is not allowed "
                "(only numpy array and scalar reconstruction is)"
            ) from None

    def persistent_load(self, pid: Any) -> Any:
        raise pickle.UnpicklingError("pickle persistent ids are not allowed")


def _read_header(fp: BinaryIO) -> np.dtype:
    version = npformat.read_magic(fp)
    if version == (1, 0):
        _, _, dtype = npformat.read_array_header_1_0(fp)
    else:
        # 2.0 and 3.0 share the layout; 3.0's header is UTF-8 where 2.0's is latin-1,
        # which differ only outside ASCII (structured field names).
        _, _, dtype = npformat.read_array_header_2_0(fp)
    return dtype


def load_npz(path: str | os.PathLike[str]) -> dict[str, object]:
    """Every member of the ``.npz`` at ``path``, by name without ``.npy``, in archive
    order: numeric members as numpy arrays, object members unpickled restrictedly (a
    0-d object array as its item, e.g. Contact-GraspNet's dict; others as object
    arrays).

    Raises :class:`pickle.UnpicklingError` (``member 'NAME': ...``) when an object
    member's pickle names a forbidden global or is malformed, and numpy's errors for a
    bad numeric member.
    """
    out: dict[str, object] = {}
    with np.load(path, allow_pickle=False) as npz, zipfile.ZipFile(path) as zf:
        for info in zf.infolist():
            name = info.filename.removesuffix(".npy")
            with zf.open(info) as fp:
                dtype = _read_header(fp)
                if not dtype.hasobject:
                    out[name] = npz[name]
                    continue
                try:
                    value = SafeUnpickler(fp).load()
                except Exception as e:
                    raise pickle.UnpicklingError(f"member '{name}': {e}") from e
            if isinstance(value, np.ndarray) and value.dtype.hasobject and value.ndim == 0:
                value = value.item()
            out[name] = value
    return out
