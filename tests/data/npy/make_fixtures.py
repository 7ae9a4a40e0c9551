#!/usr/bin/env python3
"""Make the .npy / .npz fixtures of pgsel's numpy reader (io::npy, io::pickle) and
expected.json, the values numpy put in, so the tests compare against numpy's own data.

usage: /work/venv/bin/python tests/data/npy/make_fixtures.py   (writes next to itself)

Numeric files come from np.save / np.savez / np.savez_compressed / numpy.lib.format.
Contact-GraspNet-like files are np.savez of dicts keyed by segment id, as
contact_graspnet's inference.py saves them: each member is a 0-d object array holding
a dict, which np.savez pickles into the member (numpy.lib.format.write_array; protocol
3 in numpy 1.x, 4 in numpy 2.4, which made these files). Other protocols are wrapped by hand into an npy member with
dtype '|O' (`object_npy`): pickle.dumps(array, protocol=P) after the header numpy would
write.

numpy 1.x style: numpy 1.x names its reconstruction globals `numpy.core.multiarray`
where numpy 2.x writes `numpy._core.multiarray`. A protocol-3 stream (numpy 1.x's
write_array protocol) has no FRAME and spells globals as newline-terminated GLOBAL text,
with no length prefix, so replacing the module name bytes gives exactly the stream
numpy 1.x writes; the script asserts the replacement happened and that the stream has
no FRAME opcode.

Hostile files are built by hand and never unpickled here: a member whose pickle calls
os.system, a truncated array, headers claiming huge shapes, lists nested 2000 deep.

The random data is seeded, and zip members carry no wall-clock time (np.savez and
`write_zip` both date them 1980-01-01), so a re-run with the same numpy reproduces every
file byte for byte.
"""

from __future__ import annotations

import io
import json
import pickle
import pickletools
import zipfile
from pathlib import Path

import numpy as np
from numpy.lib import format as npformat

HERE = Path(__file__).resolve().parent
RNG = np.random.default_rng(20240611)
EXPECTED: dict[str, object] = {}


def enc(v):
    """A Python value as tagged JSON (the shape of pgsel's PyValue)."""
    if isinstance(v, np.ndarray):
        if v.dtype == object:
            if v.ndim == 0:
                return enc(v.item())
            return {"list": [enc(x) for x in v.ravel(order="C")]}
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


def save_npy(name: str, a: np.ndarray, **kw) -> None:
    np.save(HERE / name, a, **kw)
    EXPECTED[name] = enc(a)


def write_npy_version(name: str, a: np.ndarray, version) -> None:
    buf = io.BytesIO()
    npformat.write_array(buf, a, version=version)
    (HERE / name).write_bytes(buf.getvalue())
    EXPECTED[name] = enc(a)


def object_npy(value, protocol: int, rename: bytes | None = None) -> bytes:
    """An npy member holding `value` as a 0-d object array pickled with `protocol`."""
    a = np.empty((), dtype=object)
    a[()] = value
    buf = io.BytesIO()
    npformat.write_array_header_1_0(buf, npformat.header_data_from_array_1_0(a))
    stream = pickle.dumps(a, protocol=protocol)
    if rename is not None:
        ops = {op.name for op, _, _ in pickletools.genops(stream)}
        assert "FRAME" not in ops and "STACK_GLOBAL" not in ops, ops
        assert stream.count(b"numpy._core.multiarray\n") > 0
        stream = stream.replace(b"numpy._core.multiarray\n", rename + b"\n")
    return buf.getvalue() + stream


def write_zip(name: str, members: dict[str, bytes], compress=zipfile.ZIP_STORED) -> None:
    with zipfile.ZipFile(HERE / name, "w", compression=compress) as z:
        for member, data in members.items():
            z.writestr(zipfile.ZipInfo(member + ".npy", date_time=(1980, 1, 1, 0, 0, 0)), data)


def savez(name: str, compressed: bool = False, **members) -> None:
    (np.savez_compressed if compressed else np.savez)(HERE / name, **members)
    EXPECTED[name] = {"members": [[k, enc(np.asanyarray(v))] for k, v in members.items()]}


def grasps(n: int, dtype) -> np.ndarray:
    """A GraspGroup array: score, width, height, depth, rotation (9), translation (3),
    object id."""
    g = RNG.normal(size=(n, 17)).astype(dtype)
    g[:, 0] = RNG.uniform(0, 1, n)
    g[:, 16] = RNG.integers(0, 88, n)
    return g


def cgn(keys, n_per_key=(3, 2, 1), openings=False):
    """Contact-GraspNet's output dicts, keyed by segment id."""
    out = {"pred_grasps_cam": {}, "scores": {}, "contact_pts": {}}
    if openings:
        out["gripper_openings"] = {}
    for k, n in zip(keys, n_per_key):
        poses = np.tile(np.eye(4, dtype=np.float32), (n, 1, 1))
        poses[:, :3, 3] = RNG.normal(size=(n, 3)).astype(np.float32)
        out["pred_grasps_cam"][k] = poses
        out["scores"][k] = RNG.uniform(0, 1, n).astype(np.float32)
        out["contact_pts"][k] = RNG.normal(size=(n, 3)).astype(np.float32)
        if openings:
            out["gripper_openings"][k] = RNG.uniform(0, 0.08, n).astype(np.float32)
    return out


def main() -> None:
    # GraspNet-1Billion GraspGroup arrays.
    save_npy("grasps_f32.npy", grasps(8, np.float32))
    save_npy("grasps_f64.npy", grasps(5, np.float64))
    save_npy("fortran_f8.npy", np.asfortranarray(RNG.normal(size=(3, 4))))
    save_npy("fortran_i4_3d.npy", np.asfortranarray(np.arange(24, dtype=np.int32).reshape(2, 3, 4) - 7))
    save_npy("big_endian_f4.npy", grasps(3, np.float32).astype(">f4"))
    save_npy("big_endian_i8.npy", np.array([[-(2**40), -1, 0], [1, 2**52, 7]], dtype=">i8"))
    save_npy("scalar_f8.npy", np.array(2.5))
    save_npy("empty_f4.npy", np.zeros((0, 17), np.float32))
    write_npy_version("version2_f4.npy", grasps(2, np.float32), (2, 0))
    write_npy_version("version3_u2.npy", np.array([[1, 65535], [300, 0]], np.uint16), (3, 0))

    every = {
        "i1": np.array([-128, 0, 127], np.int8),
        "u1": np.array([0, 200, 255], np.uint8),
        "i2": np.array([-32768, 5], "<i2"),
        "u2": np.array([65535, 1], "<u2"),
        "i4": np.array([[-(2**31)], [2**31 - 1]], "<i4"),
        "u4": np.array([2**32 - 1], "<u4"),
        "i8": np.array([-(2**62), 3], "<i8"),
        "u8": np.array([2**53, 9], "<u8"),
        "b1": np.array([True, False, True]),
        "f4": grasps(2, np.float32),
        "f8": grasps(2, np.float64),
        "be_i2": np.array([-2, 513], ">i2"),
        "be_u4": np.array([1, 2**31], ">u4"),
    }
    savez("numeric.npz", **every)
    savez("numeric_compressed.npz", compressed=True, grasp_group=grasps(6, np.float32), ids=np.arange(6))

    # Contact-GraspNet: np.savez of dicts (numpy's own pickling of object members).
    savez("cgn_int_key.npz", **cgn([-1], (4,)))
    savez("cgn_float_keys.npz", **cgn([np.float32(1.0), np.float32(3.0), -1]))
    savez("cgn_openings.npz", **cgn([np.float32(2.0), np.float32(5.0)], (2, 3), openings=True))
    savez("cgn_int_keys.npz", **cgn([np.uint8(4), np.int64(2), np.int16(-3)]))

    # The same dicts pickled with other protocols, and numpy 1.x's module name.
    for protocol in (0, 1, 2, 5):
        d = cgn([np.float32(1.0), -1], (2, 1))
        name = f"cgn_protocol{protocol}.npz"
        write_zip(name, {k: object_npy(v, protocol) for k, v in d.items()})
        EXPECTED[name] = {"members": [[k, enc(v)] for k, v in d.items()]}
    d = cgn([np.float32(1.0), np.int64(7), -1], (2, 1, 3), openings=True)
    write_zip("cgn_numpy1.npz", {k: object_npy(v, 3, rename=b"numpy.core.multiarray") for k, v in d.items()})
    EXPECTED["cgn_numpy1.npz"] = {"members": [[k, enc(v)] for k, v in d.items()]}

    # An n-d object array (items in C order whatever the layout) and nested values.
    obj = np.empty((2, 3), dtype=object, order="F")
    for i, item in enumerate([1, "two", 3.5, None, (4, b"\x00\xff"), [np.float64(6.0), True]]):
        obj[divmod(i, 3)] = item
    assert obj.flags.f_contiguous and not obj.flags.c_contiguous
    savez("object_2d.npz", table=obj, nested=np.array({"a": [1, {"b": np.arange(3, dtype=np.int16)}]}, dtype=object))

    # Hostile files. The os.system pickle is bytes written here, never loaded:
    # GLOBAL 'os system', BINUNICODE 'echo pwned', TUPLE1, REDUCE, STOP.
    good = object_npy({-1: np.zeros((1, 3), np.float32)}, 4)
    header = io.BytesIO()
    npformat.write_array_header_1_0(header, {"descr": "|O", "fortran_order": False, "shape": ()})
    evil = b"\x80\x02cos\nsystem\nX\x0a\x00\x00\x00echo pwned\x85R."
    write_zip("hostile_os_system.npz", {"pred_grasps_cam": good, "scores": header.getvalue() + evil})

    g64 = io.BytesIO()
    np.save(g64, grasps(64, np.float32))
    raw = g64.getvalue()
    (HERE / "hostile_truncated.npy").write_bytes(raw[: len(raw) - 352])  # 4000 of 4352 data bytes

    for name, shape in (("hostile_huge_shape.npy", (2**40, 2**40, 17)), ("hostile_big_shape.npy", (10**12, 17))):
        buf = io.BytesIO()
        npformat.write_array_header_1_0(buf, {"descr": "<f4", "fortran_order": False, "shape": shape})
        (HERE / name).write_bytes(buf.getvalue() + b"\x00" * 8)

    depth = 2000
    nested = b"\x80\x04" + b"]" * depth + b"a" * (depth - 1) + b"."
    (HERE / "hostile_deep_nesting.npy").write_bytes(header.getvalue() + nested)
    EXPECTED["hostile_deep_nesting.npy"] = {"nested_list_depth": depth}

    lines = [f"{json.dumps(k)}: {json.dumps(EXPECTED[k])}" for k in sorted(EXPECTED)]
    (HERE / "expected.json").write_text("{\n" + ",\n".join(lines) + "\n}\n")


if __name__ == "__main__":
    main()
