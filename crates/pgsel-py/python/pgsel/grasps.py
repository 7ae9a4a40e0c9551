"""Grasp files and grasp sampling: ``pgsel.grasps.load`` reads detector output (GPD,
GraspNet-1Billion, Contact-GraspNet) or pgsel's own grasp files into numpy arrays with
the same readers scenes use; ``pgsel.grasps.read_npz`` opens a Contact-GraspNet ``.npz``
without ``allow_pickle=True`` (a restricted unpickler that only rebuilds numpy arrays and
scalars). Hand frames and their default ``hand_to_tcp`` are in ``docs/grasp-sources.md``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import json

import numpy as np

from . import _pgsel

__all__ = ["Grasps", "Sampled", "load", "read_npz", "sample", "FORMATS"]

FORMATS = ("gpd", "graspnet", "contact_graspnet", "pgsel")


@dataclass(frozen=True)
class Grasps:
    """Grasps read from a file.

    ``poses`` are ``(N, 4, 4)`` TCP poses ``T_FG = T_FH · T_HG`` in the file's frame
    (the format's hand frame mapped onto the TCP by ``hand_to_tcp``); ``scores`` and
    ``widths`` are ``(N,)`` with NaN where the format has none; ``rows`` are the 0-based
    rows in the file; ``ids`` are the names a scene gives them (``<file stem>-<row>``).
    """

    poses: np.ndarray
    scores: np.ndarray
    widths: np.ndarray
    rows: np.ndarray
    ids: list[str]

    def __len__(self) -> int:
        return len(self.ids)


def load(
    path: str | os.PathLike[str],
    format: str,
    *,
    hand_to_tcp: Any = None,
    select: dict[str, Any] | None = None,
) -> Grasps:
    """Read a grasp file.

    ``format`` is one of ``gpd``, ``graspnet``, ``contact_graspnet``, ``pgsel``;
    ``hand_to_tcp`` a 4×4 ``T_HG`` (default: the format's, for the bundled Panda);
    ``select`` as in scenes: ``{object_id, segment, min_score, top}``.
    Raises :class:`pgsel.GraspFileError` naming the file and row for a bad file,
    :class:`pgsel.PgselIOError` when it cannot be read.
    """
    select = dict(select or {})
    unknown = set(select) - {"object_id", "segment", "min_score", "top"}
    if unknown:
        raise _pgsel.ArgumentError(
            f"select: unknown key(s) {sorted(unknown)} (expected object_id, segment, min_score, top)"
        )
    d = _pgsel._load_grasps(
        os.fspath(path),
        format,
        None if hand_to_tcp is None else np.asarray(hand_to_tcp, dtype=float),
        select.get("object_id"),
        select.get("segment"),
        select.get("min_score"),
        select.get("top"),
    )
    return Grasps(d["poses"], d["scores"], d["widths"], d["rows"], list(d["ids"]))


def read_npz(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The members of an ``.npz`` file, object members (Contact-GraspNet's dicts)
    unpickled by a restricted unpickler that accepts only numpy's array and scalar
    reconstruction and never executes code. Raises ``pickle.UnpicklingError`` naming
    any other global the file asks for."""
    from ._safe_pickle import load_npz

    return load_npz(path)


@dataclass(frozen=True)
class Sampled:
    """Grasps from the sampler: ``poses`` ``(N, 4, 4)`` ``T_CG`` and their ``ids``."""

    poses: np.ndarray
    ids: list[str]

    def __len__(self) -> int:
        return len(self.ids)


def sample(spec: Any, shape: Any = None) -> Sampled:
    """Sample grasps on a cylinder, box or sphere (``docs/sampler.md``): ``spec`` is a
    sampler spec dict (or a list of them) as a scene's ``grasps_sample``; ``shape`` an
    ``object.shape`` dict for specs that name none. Deterministic."""
    from ._util import json_default

    d = _pgsel._sample_grasps(
        json.dumps(spec, default=json_default),
        None if shape is None else json.dumps(shape, default=json_default),
    )
    return Sampled(d["poses"], list(d["ids"]))
