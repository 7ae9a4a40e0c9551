"""pgsel._safe_pickle.load_npz against tests/data/npy (made by make_fixtures.py): the
values numpy put in (expected.json), and every forbidden pickle refused without being
run."""

from __future__ import annotations

import importlib.util
import io
import json
import os
import pickle
import re
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest
from numpy.lib import format as npformat

REPO = Path(__file__).resolve().parents[3]
DATA = REPO / "tests/data/npy"
SOURCE = REPO / "crates/pgsel-py/python/pgsel/_safe_pickle.py"

try:
    from pgsel import _safe_pickle as sp
except ImportError:  # an installed wheel older than the module: test the source file
    spec = importlib.util.spec_from_file_location("pgsel_safe_pickle", SOURCE)
    assert spec is not None and spec.loader is not None
    sp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sp)

EXPECTED = json.loads((DATA / "expected.json").read_text())
NPZ = sorted(k for k in EXPECTED if k.endswith(".npz"))
FORBIDDEN = "is not allowed (only numpy array and scalar reconstruction is)"


def enc(v):
    """The tagged JSON form make_fixtures.py wrote."""
    if isinstance(v, np.ndarray):
        if v.dtype == object:
            return enc(v.item()) if v.ndim == 0 else {"list": [enc(x) for x in v.ravel(order="C")]}
        return {"array": {"shape": list(v.shape), "data": [float(x) for x in v.ravel(order="C")]}}
    if isinstance(v, (bool, np.bool_)):
        return {"bool": bool(v)}
    if isinstance(v, (int, np.integer)):
        return {"int": int(v)}
    if isinstance(v, (float, np.floating)):
        return {"float": float(v)}
    if isinstance(v, str):
        return {"str": v}
    if isinstance(v, (bytes, bytearray)):
        return {"bytes": bytes(v).hex()}
    if v is None:
        return {"none": None}
    if isinstance(v, tuple):
        return {"tuple": [enc(x) for x in v]}
    if isinstance(v, list):
        return {"list": [enc(x) for x in v]}
    if isinstance(v, dict):
        return {"dict": [[enc(k), enc(x)] for k, x in v.items()]}
    raise TypeError(type(v))


def object_member(stream: bytes) -> bytes:
    """An npy member with dtype '|O' holding `stream` as its pickle."""
    buf = io.BytesIO()
    npformat.write_array_header_1_0(buf, {"descr": "|O", "fortran_order": False, "shape": ()})
    return buf.getvalue() + stream


def npz(tmp_path: Path, **members: bytes) -> Path:
    path = tmp_path / "t.npz"
    with zipfile.ZipFile(path, "w") as z:
        for name, data in members.items():
            z.writestr(name + ".npy", data)
    return path


@pytest.fixture
def no_system(monkeypatch):
    """Fail the test if anything reaches os.system."""
    calls = []
    monkeypatch.setattr(os, "system", lambda *a: calls.append(a))
    yield calls
    assert calls == []


@pytest.mark.parametrize("name", NPZ)
def test_fixtures_match_numpy(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy 1.x names must not import numpy.core
        got = sp.load_npz(DATA / name)
    want = EXPECTED[name]["members"]
    assert list(got) == [m for m, _ in want]
    for member, value in want:
        assert enc(got[member]) == value, member


def test_contact_graspnet_dict():
    got = sp.load_npz(DATA / "cgn_float_keys.npz")
    scores = got["scores"]
    assert list(scores) == [1.0, 3.0, -1]
    assert isinstance(list(scores)[0], np.float32) and type(list(scores)[2]) is int
    assert scores[3.0].dtype == np.float32 and scores[3.0].shape == (2,)
    assert got["pred_grasps_cam"][-1].shape == (1, 4, 4)


def test_os_system_refused(no_system):
    want = "member 'scores': pickle global 'os.system' " + FORBIDDEN
    with pytest.raises(pickle.UnpicklingError, match="^" + re.escape(want) + "$"):
        sp.load_npz(DATA / "hostile_os_system.npz")


@pytest.mark.parametrize(
    "stream, message",
    [
        (b"\x80\x04\x8c\x08builtins\x8c\x04eval\x93X\x01\x00\x00\x001\x85R.", "pickle global 'builtins.eval' " + FORBIDDEN),
        (b"\x80\x02cos\nsystem\n)\x81.", "pickle global 'os.system' " + FORBIDDEN),
        (b"(ios\nsystem\nX\x02\x00\x00\x00ls.", "pickle global 'os.system' " + FORBIDDEN),
        (b"\x80\x02cnumpy.lib.npyio\nload\n.", "pickle global 'numpy.lib.npyio.load' " + FORBIDDEN),
        (b"Pid\n.", "persistent ids are not allowed"),
        (b"\x80\x02cnumpy\nndarray\nJ\x00\xca\x9a;\x85R.", "not callable"),
        (b"\x80\x02cnumpy\nndarray\nJ\x00\xca\x9a;\x85\x81.", "NEWOBJ class argument must be a type"),
        (
            b"\x80\x02cnumpy._core.multiarray\n_reconstruct\ncnumpy\nndarray\nJ\x00\xca\x9a;\x85C\x01b\x87R.",
            r"_reconstruct(numpy.ndarray (as a _reconstruct argument only), (1000000000,), ...) is not allowed",
        ),
        (b"\x80\x02c_codecs\nencode\nX\x01\x00\x00\x00aX\x04\x00\x00\x00zlib\x86R.", "codec 'zlib' is not allowed"),
    ],
)
def test_forbidden_pickles(tmp_path, no_system, stream, message):
    path = npz(tmp_path, pred_grasps_cam=object_member(stream))
    with pytest.raises(pickle.UnpicklingError) as e:
        sp.load_npz(path)
    assert str(e.value).startswith("member 'pred_grasps_cam': "), e.value
    assert message in str(e.value)


def test_deep_nesting_loads_iteratively(tmp_path):
    # Python's unpickler builds nested lists without recursion; the Rust reader refuses
    # more than 100 levels (a bound on its output, not a safety need here).
    path = npz(tmp_path, deep=(DATA / "hostile_deep_nesting.npy").read_bytes())
    v = sp.load_npz(path)["deep"]
    depth = 0
    while isinstance(v, list):
        depth += 1
        v = v[0] if v else None
    assert depth == EXPECTED["hostile_deep_nesting.npy"]["nested_list_depth"]


def test_numeric_errors_are_numpys(tmp_path):
    data = (DATA / "hostile_truncated.npy").read_bytes()
    with pytest.raises(ValueError):
        sp.load_npz(npz(tmp_path, g=data))
