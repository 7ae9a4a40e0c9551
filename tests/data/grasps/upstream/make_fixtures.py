#!/usr/bin/env python3
"""Write grasp files in each upstream detector's own format, and their expected TCPs.

Independent of pgsel: only numpy and the standard library. Every piece of upstream
geometry or formatting used below is transcribed (math only, no code copied) from the
upstream sources cited next to it; README.md beside this script has the full citations.
Upstream commits read:

  GPD 2.x   atenpas/gpd                 6327f20eabfcba41a05fdd2e2ba408153dc2e958 (master; the files
                                        cited are unchanged since tag 2.0.0 = 6c6f975)
  GPD 1.x   atenpas/gpg                 b4f1fee23e36e53a10b71fb80d3e0da157a52bea (the Grasp class
                                        GPD 1.0.0-1.5.0 build on); atenpas/gpd tag 1.5.0 = 7222a24
  gpd_ros   atenpas/gpd_ros             9ae524193acecd465ef324c1f3c621a38ae9c31d
  GraspNet  graspnet/graspnetAPI        bd6783c3effdebd895abfba8b96dc22a42ec3b5a
  CGN       NVlabs/contact_graspnet     721706067cc7f7889c32afe7b4f7955eb90bd866
  YAML/JSON ros2/rosidl_runtime_py      3327b1dc488af514017c5446ffff12d102bbe94a
            ros2/ros2cli                e20d2c664fc2981b0b80ebed534e5becc6fdbf34
            RobotWebTools/rosbridge_suite ros1 branch 55a6bdb20842a3f7f0e17931b7856c3d8700f9fb

Run from anywhere:  python tests/data/grasps/upstream/make_fixtures.py
Output is deterministic: numpy's legacy RandomState (stream-stable across numpy versions),
no time stamps (the zip entry times inside the .npz files are set to 1980-01-01).
"""

import io
import json
import os
import re
import struct
import sys
import zipfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SEED = 20240611
N = 6

# Camera pose in the world, T_W,cam (fixed, non-trivial). Unit quaternion with exact decimal
# components (0.81+0.09+0.01+0.09 = 1); its matrix is rational:
# [[0.8,-0.48,0.36],[-0.6,-0.64,0.48],[0,-0.6,-0.8]] (the camera looks down and forward).
CAM_POSITION = [0.35, -0.45, 0.9]
CAM_QUAT_XYZW = [-0.9, 0.3, -0.1, 0.3]

# --- GPD hand geometry: defaults shipped in atenpas/gpd cfg/hand_geometry.cfg:8-12
# (= cfg/ros_eigen_params.cfg:13-17, and the fall-backs in src/gpd/candidate/hand_geometry.cpp:25-30;
# GPD 1.x: atenpas/gpg cfg/params.cfg:7-11, gpd 1.5.0 launch/hand_geometry.launch:11-16).
GPD_FINGER_WIDTH = 0.01
GPD_HAND_OUTER_DIAMETER = 0.12
GPD_HAND_DEPTH = 0.06
GPD_HAND_HEIGHT = 0.02
GPD_INIT_BITE = 0.01

# --- graspnetAPI plot_gripper_pro_max constants (graspnetAPI/utils/utils.py:472-475).
GN_HEIGHT = 0.004
GN_FINGER_WIDTH = 0.004
GN_TAIL_LENGTH = 0.04
GN_DEPTH_BASE = 0.02
GN_GRASP_HEIGHT = 0.02  # the array's 'height' column as GraspNet writes it (Grasp() default, grasp.py:26)

# --- Contact-GraspNet (contact_graspnet/contact_graspnet.py:193 default; config.yaml:3, :179, :182).
CGN_GRIPPER_DEPTH = 0.1034
CGN_GRIPPER_WIDTH = 0.08
CGN_EXTRA_OPENING = 0.005
# gripper_control_points/panda_gripper_coords.yml:2,4 (finger centres, flat pads) and :6,8 (tips).
CGN_LEFT_CENTER_FLAT = np.array([0.0399, 0.0, 0.1034])
CGN_RIGHT_CENTER_FLAT = np.array([-0.0399, 0.0, 0.1034])
CGN_LEFT_TIP_FLAT = np.array([0.0399, 0.0, 0.112204])
CGN_RIGHT_TIP_FLAT = np.array([-0.0399, 0.0, 0.112204])

ROS1_HEADER = {"seq": 42, "stamp": {"secs": 1700000000, "nsecs": 250000000},
               "frame_id": "camera_color_optical_frame"}
ROS2_HEADER = {"stamp": {"sec": 1700000000, "nanosec": 250000000},
               "frame_id": "camera_color_optical_frame"}


# ----------------------------------------------------------------------------------------
# small math
# ----------------------------------------------------------------------------------------
def quat_to_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def pose(R, p):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def tcp_pose(midpoint, approach, closing):
    """pgsel's TCP rule: origin = fingertip midpoint, z = approach, y = closing, x = y × z."""
    z = unit(approach)
    y = unit(closing)
    y = unit(y - np.dot(y, z) * z)
    return pose(np.column_stack([np.cross(y, z), y, z]), midpoint)


def lst(a):
    return [float(x) for x in np.asarray(a, dtype=np.float64).ravel()]


def mat(T):
    return [lst(row) for row in np.asarray(T, dtype=np.float64)]


# ----------------------------------------------------------------------------------------
# number formatting as the upstream writers do it
# ----------------------------------------------------------------------------------------
def cpp_to_string(x):
    """std::to_string(double): vsnprintf("%f") (libstdc++ basic_string.h, C++11..C++23)."""
    return "%f" % x


def boost_lexical_cast_string(x):
    """boost::lexical_cast<std::string>(double): sprintf("%.*g", 17) (boost/lexical_cast/detail/
    converter_lexical_streams.hpp shl_real_type; precision 2 + 53*30103/100000 = 17 from
    boost/detail/lcast_precision.hpp)."""
    return "%.17g" % x


def ostream_double(x):
    """std::ofstream << double with the default stream state: %g, precision 6."""
    return "%g" % x


def f32(x):
    """A std_msgs/Float32 value as a ROS client hands it to Python (float32 widened to double)."""
    return float(np.float32(x))


def yaml_float(x):
    """PyYAML's represent_float (used by rosidl_runtime_py.message_to_yaml)."""
    if x != x:
        return ".nan"
    if x == float("inf"):
        return ".inf"
    if x == float("-inf"):
        return "-.inf"
    s = repr(float(x)).lower()
    if "." not in s and "e" in s:
        s = s.replace("e", ".0e", 1)
    return s


def yaml_scalar(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return yaml_float(v)
    if isinstance(v, str):
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_/]*", v) and v.lower() not in (
                "true", "false", "null", "yes", "no", "on", "off", "y", "n", "~"):
            return v
        return "'" + v.replace("'", "''") + "'"
    raise TypeError(type(v))


def yaml_block(obj, indent=0):
    """PyYAML's yaml.dump(..., default_flow_style=False) for nested dicts/lists of scalars,
    as rosidl_runtime_py.message_to_yaml (convert.py:59-96) calls it: mappings in insertion
    order, block sequences not indented under their key ("key:\\n- item")."""
    pad = " " * indent
    out = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            if isinstance(v, dict) and v:
                out.append(f"{pad}{k}:\n" + yaml_block(v, indent + 2))
            elif isinstance(v, list) and v:
                out.append(f"{pad}{k}:\n" + yaml_block(v, indent))
            elif isinstance(v, list):
                out.append(f"{pad}{k}: []\n")
            elif isinstance(v, dict):
                out.append(f"{pad}{k}: {{}}\n")
            else:
                out.append(f"{pad}{k}: {yaml_scalar(v)}\n")
    elif isinstance(obj, list):
        for item in obj:
            if isinstance(item, dict) and item:
                body = yaml_block(item, indent + 2)
                out.append(pad + "- " + body[indent + 2:])
            else:
                out.append(f"{pad}- {yaml_scalar(item)}\n")
    return "".join(out)


# ----------------------------------------------------------------------------------------
# upstream gripper models (transcribed geometry)
# ----------------------------------------------------------------------------------------
def gpd_fingers(position, approach, binormal, axis):
    """GPD's drawn hand (atenpas/gpd src/gpd/util/plot.cpp:383-406): finger boxes of length
    hand_depth along approach, width finger_width along binormal, height hand_height along
    axis, centred at position ∓ (outer_diameter/2 - finger_width/2)·binormal
    + hand_depth/2·approach. position is the hand base ("bottom", finger_hand.cpp:28-30,
    hand.cpp:41-45, hand.h:267); the fingertips ("top") are hand_depth further along approach.
    Returns (left_tip_centre, right_tip_centre, left_base_centre)."""
    p, a, b = (np.asarray(v, dtype=np.float64) for v in (position, approach, binormal))
    hw = 0.5 * GPD_HAND_OUTER_DIAMETER
    left_bottom = p - (hw - 0.5 * GPD_FINGER_WIDTH) * b
    right_bottom = p + (hw - 0.5 * GPD_FINGER_WIDTH) * b
    left_center = left_bottom + 0.5 * GPD_HAND_DEPTH * a
    right_center = right_bottom + 0.5 * GPD_HAND_DEPTH * a
    # the fingertip face of a box of length hand_depth along approach
    left_tip = left_center + 0.5 * GPD_HAND_DEPTH * a
    right_tip = right_center + 0.5 * GPD_HAND_DEPTH * a
    return left_tip, right_tip, left_bottom


def graspnet_mesh_box(width, height, depth):
    """create_mesh_box (graspnetAPI/utils/utils.py:372-384): the 8 corners of
    [0,width]×[0,height]×[0,depth]."""
    return np.array([[0, 0, 0], [width, 0, 0], [0, 0, depth], [width, 0, depth],
                     [0, height, 0], [width, height, 0], [0, height, depth],
                     [width, height, depth]], dtype=np.float64)


def graspnet_finger_boxes(center, R, width, depth):
    """plot_gripper_pro_max (graspnetAPI/utils/utils.py:471-514): the left and right finger
    boxes' 8 corners each, in the file's frame (vertices = R·v + center, line 514)."""
    L = depth + GN_DEPTH_BASE + GN_FINGER_WIDTH
    left = graspnet_mesh_box(L, GN_FINGER_WIDTH, GN_HEIGHT)                     # line 484
    right = graspnet_mesh_box(L, GN_FINGER_WIDTH, GN_HEIGHT)                    # line 485
    left += [-(GN_DEPTH_BASE + GN_FINGER_WIDTH), -(width / 2 + GN_FINGER_WIDTH),
             -GN_HEIGHT / 2]                                                    # lines 491-493
    right += [-(GN_DEPTH_BASE + GN_FINGER_WIDTH), width / 2, -GN_HEIGHT / 2]    # lines 497-499
    R = np.asarray(R, dtype=np.float64)
    c = np.asarray(center, dtype=np.float64)
    return left @ R.T + c, right @ R.T + c, left, right


def graspnet_tips(center, R, width, depth):
    """Fingertip faces' centres: the 4 corners of each finger box with the largest local x."""
    left_w, right_w, left_l, right_l = graspnet_finger_boxes(center, R, width, depth)
    def face(world, local, far):
        xs = local[:, 0]
        sel = np.isclose(xs, xs.max() if far else xs.min(), rtol=0, atol=1e-12)
        assert sel.sum() == 4
        return world[sel].mean(axis=0)
    return (face(left_w, left_l, True), face(right_w, right_l, True),
            face(left_w, left_l, False))


def cgn_build_6d_grasp(approach, base, contact, thickness, gripper_depth=CGN_GRIPPER_DEPTH):
    """build_6d_grasp, numpy branch (contact_graspnet/contact_graspnet.py:218-229):
    x = base/|base|, z = approach/|approach|, y = z × x normalised,
    t = contact + thickness/2·x - gripper_depth·z."""
    T = np.eye(4)
    T[:3, 0] = unit(base)
    T[:3, 2] = unit(approach)
    T[:3, 1] = unit(np.cross(T[:3, 2], T[:3, 0]))
    T[:3, 3] = np.asarray(contact) + thickness / 2 * T[:3, 0] - gripper_depth * T[:3, 2]
    return T


def cgn_finger_points(T):
    """The Panda model's finger-centre (contact) and fingertip points, gripper frame ->
    file frame (panda_gripper_coords.yml; mesh_utils.py:109-111 uses the *_center_flat
    points as the contact-ray origins)."""
    T = np.asarray(T, dtype=np.float64)
    f = lambda v: T[:3, :3] @ v + T[:3, 3]
    return (f(CGN_LEFT_CENTER_FLAT), f(CGN_RIGHT_CENTER_FLAT),
            f(CGN_LEFT_TIP_FLAT), f(CGN_RIGHT_TIP_FLAT))


# ----------------------------------------------------------------------------------------
# writers (emulating the upstream writer of each format)
# ----------------------------------------------------------------------------------------
def write_gpd_hands_2x(path, hands):
    """gpd::candidate::Hand::writeHandsToFile (atenpas/gpd src/gpd/candidate/hand.cpp:47-64,
    vectorToString :80-86): per hand one line
    position, axis, approach, binormal (each component std::to_string + ","), then
    std::to_string(width) and "\\n"."""
    with open(path, "w", newline="\n") as f:
        for h in hands:
            s = ""
            for v in (h["position"], h["axis"], h["approach"], h["binormal"]):
                for x in v:
                    s += cpp_to_string(x) + ","
            f.write(s + cpp_to_string(h["width"]) + "\n")


def write_gpd_hands_1x(path, hands):
    """Grasp::writeHandsToFile (atenpas/gpg src/gpg/grasp.cpp:72-88, vectorToString :109-117):
    bottom, surface, axis, approach, binormal (each component boost::lexical_cast<std::string>
    + ","), then boost::lexical_cast<double>(width) streamed with the default precision."""
    with open(path, "w", newline="\n") as f:
        for h in hands:
            s = ""
            for v in (h["bottom"], h["surface"], h["axis"], h["approach"], h["binormal"]):
                for x in v:
                    s += boost_lexical_cast_string(x) + ","
            f.write(s + ostream_double(h["width"]) + "\n")


def ros_point(v):
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def grasp_config(h, scalars_as_numbers=False):
    """gpd_ros/GraspConfig (msg/GraspConfig.msg:6-17) filled as GraspMessages::convertToGraspMsg
    does (src/gpd_ros/grasp_messages.cpp:16-28)."""
    w, s = f32(h["width"]), f32(h["score"])
    return {
        "position": ros_point(h["position"]),
        "approach": ros_point(h["approach"]),
        "binormal": ros_point(h["binormal"]),
        "axis": ros_point(h["axis"]),
        "width": w if scalars_as_numbers else {"data": w},
        "score": s if scalars_as_numbers else {"data": s},
        "sample": ros_point(h["sample"]),
    }


def write_gpd_json(path, hands):
    """The message dict rosbridge (ROS 1) publishes for a gpd_ros/GraspConfigList:
    fields in __slots__ order (message_conversion.py _from_object_inst), times as
    {secs, nsecs}, floats as Python floats, serialised by json.dumps."""
    msg = {"header": ROS1_HEADER, "grasps": [grasp_config(h) for h in hands]}
    with open(path, "w", newline="\n") as f:
        f.write(json.dumps(msg, indent=2) + "\n")
    return msg


def write_gpd_yaml(path, hands, scalars_as_numbers=False):
    """`ros2 topic echo --full-length` of a gpd_ros/GraspConfigList (ROS 2 port of the same
    .msg): message_to_yaml(msg) printed with end='---\\n' (ros2topic/verb/echo.py:316-320,
    rosidl_runtime_py/convert.py:66-96)."""
    msg = {"header": ROS2_HEADER,
           "grasps": [grasp_config(h, scalars_as_numbers) for h in hands]}
    with open(path, "w", newline="\n") as f:
        f.write(yaml_block(msg) + "---\n")
    return msg


def fix_zip_times(path):
    """Set every entry's DOS time/date in an .npz (a zip) to 1980-01-01 00:00, in place;
    nothing else changes (CRCs do not cover the headers)."""
    data = bytearray(open(path, "rb").read())
    with zipfile.ZipFile(io.BytesIO(bytes(data))) as z:
        infos = z.infolist()
        pos = z.start_dir
    for info in infos:                       # local file headers: time at +10, date at +12
        o = info.header_offset
        assert data[o:o + 4] == b"PK\x03\x04"
        struct.pack_into("<HH", data, o + 10, 0, 0x21)
    for _ in infos:                          # central directory: time at +12, date at +14
        assert data[pos:pos + 4] == b"PK\x01\x02"
        struct.pack_into("<HH", data, pos + 12, 0, 0x21)
        n, m, k = struct.unpack_from("<HHH", data, pos + 28)
        pos += 46 + n + m + k
    open(path, "wb").write(bytes(data))


def savez(path, **arrays):
    np.savez(path, **arrays)   # contact_graspnet/inference.py:76-77 writes with np.savez
    fix_zip_times(path)


# ----------------------------------------------------------------------------------------
# readers used to compute the expected values from what was written
# ----------------------------------------------------------------------------------------
def read_csv_floats(path, n_fields):
    rows = []
    with open(path) as f:
        for line in f:
            assert line.endswith("\n")
            parts = line[:-1].split(",")
            assert len(parts) == n_fields, (path, len(parts))
            rows.append([float(x) for x in parts])
    return np.array(rows)


def read_yaml_grasps(path):
    """Minimal reader for the block YAML written above: the grasps' numbers in order."""
    text = open(path).read()
    assert text.endswith("\n---\n")
    grasps, cur, sub = [], None, None
    for line in text.splitlines():
        if line.startswith("- "):
            cur = {}
            grasps.append(cur)
            line = "  " + line[2:]
        if cur is None or not line.startswith("  "):
            continue
        m = re.fullmatch(r"( +)(\w+):(?: (.*))?", line)
        if not m:
            continue
        ind, key, val = len(m.group(1)), m.group(2), m.group(3)
        if ind == 2:
            if val is None:
                sub = {}
                cur[key] = sub
            else:
                cur[key] = float(val)
        elif ind == 4:
            sub[key] = float(val)
    return grasps


# ----------------------------------------------------------------------------------------
# the grasps
# ----------------------------------------------------------------------------------------
def draw_grasps():
    rs = np.random.RandomState(SEED)
    grasps = []
    for i in range(N):
        q = rs.normal(size=4)
        q /= np.linalg.norm(q)
        R = quat_to_matrix(q)          # columns: x, y (closing), z (approach) of the TCP
        grasps.append({
            "midpoint": np.array([rs.uniform(-0.2, 0.2), rs.uniform(-0.15, 0.15),
                                  rs.uniform(0.45, 0.9)]),
            "closing": R[:, 1].copy(),
            "approach": R[:, 2].copy(),
            "width": rs.uniform(0.012, 0.07),        # object / aperture width, m
            "score": rs.uniform(0.05, 0.99),
            "gpd_score": rs.uniform(-20.0, 350.0),   # GPD scores are unbounded classifier outputs
            "depth": [0.01, 0.02, 0.03, 0.04][rs.randint(4)],  # GraspNet's depth bins
            "bite": rs.uniform(GPD_INIT_BITE, GPD_HAND_DEPTH),
            "center": rs.uniform(-0.01, 0.01),
        })
    return grasps


def gpd_hand(g):
    """A GPD hand for the physical grasp g: frame [approach, binormal, axis] (hand.h:135-147,
    right-handed: binormal = axis × normal, local_frame.cpp:40), position = base centre."""
    a, b = g["approach"], g["closing"]
    ax = np.cross(a, b)
    position = g["midpoint"] - GPD_HAND_DEPTH * a
    # sample = position - R·(bottom, center, 0) with bottom = bite - hand_depth (hand.cpp:41-45,
    # finger_hand.cpp:28-30)
    sample = position - (g["bite"] - GPD_HAND_DEPTH) * a - g["center"] * b
    # GPD 1.x surface: R·(surface, center, 0) + sample (gpg grasp.cpp:59-69), a point on the
    # approach line through the base centre; here the object surface passes through the sample
    # (surface = 0 in the hand frame), so the fingertips are `bite` beyond it.
    surface = position + (GPD_HAND_DEPTH - g["bite"]) * a
    return {"position": position, "bottom": position, "surface": surface, "approach": a,
            "binormal": b, "axis": ax, "width": g["width"], "score": g["gpd_score"],
            "sample": sample}


def entry(row, midpoint, approach, closing, score, width, T_W_cam, grasp=None, **extra):
    a, c = unit(approach), unit(closing)
    T = tcp_pose(midpoint, a, c)
    e = {"row": row, "grasp": row if grasp is None else int(grasp)}
    e.update(extra)
    e.update({
        "fingertip_midpoint": lst(midpoint),
        "approach": lst(a),
        "closing": lst(c),
        "score": None if score is None else float(score),
        "width": None if width is None else float(width),
        "T_file_tcp": mat(T),
        "world": {
            "fingertip_midpoint": lst(T_W_cam[:3, :3] @ midpoint + T_W_cam[:3, 3]),
            "approach": lst(T_W_cam[:3, :3] @ a),
            "closing": lst(T_W_cam[:3, :3] @ c),
            "T_W_tcp": mat(T_W_cam @ T),
        },
    })
    return e


# Tolerances for a test comparing an importer's TCP with this file (see README.md, Tolerance).
_T6 = {"position_m": 1e-6, "direction": 2e-6}       # 6-decimal text
_T32 = {"position_m": 1e-6, "direction": 1e-6}      # float32 storage
_T64 = {"position_m": 1e-9, "direction": 1e-9}      # float64 / 17-digit text
TOLERANCE = {
    "gpd_hands.txt": _T6,
    "gpd_hands_1x.txt": _T64,
    "gpd_grasp_config_list.json": _T64,
    "gpd_grasp_config_list_plain.yaml": _T64,
    "gpd_grasp_config_list_scalars.yaml": _T64,
    "graspnet_f32.npy": _T32,
    "graspnet_f64.npy": _T64,
    "contact_graspnet.npz": _T32,
    "contact_graspnet_inference_full.npz": _T32,
    "contact_graspnet_inference_segments.npz": _T32,
}

R_Y90 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])    # GPD, GraspNet
R_ZM90 = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])   # Contact-GraspNet
T_HG_GPD = pose(R_Y90, [GPD_HAND_DEPTH, 0.0, 0.0])
T_HG_CGN = pose(R_ZM90, [0.0, 0.0, CGN_GRIPPER_DEPTH])


def T_HG_graspnet(depth):
    return pose(R_Y90, [float(depth), 0.0, 0.0])


def check_hand_to_tcp(T_file_hand, T_HG, e, tol):
    """The README's hand_to_tcp must take the format's hand pose to the expected TCP."""
    T = T_file_hand @ T_HG
    E = np.array(e["T_file_tcp"])
    err = np.abs(T - E).max()
    assert err < tol, (e, err)
    return err


def dump_json(obj, indent=0):
    """json with dicts one key a line and lists of numbers (or of such lists) on one line."""
    pad = " " * indent
    if isinstance(obj, dict):
        if not obj:
            return "{}"
        items = [f'{pad}  {json.dumps(k)}: {dump_json(v, indent + 2)}' for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list) and obj and all(isinstance(v, dict) for v in obj):
        items = [pad + "  " + dump_json(v, indent + 2) for v in obj]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(obj)


def main():
    os.makedirs(HERE, exist_ok=True)
    P = lambda name: os.path.join(HERE, name)
    R_W_cam = np.array([[0.8, -0.48, 0.36], [-0.6, -0.64, 0.48], [0.0, -0.6, -0.8]])
    assert np.abs(quat_to_matrix(CAM_QUAT_XYZW) - R_W_cam).max() < 1e-15
    T_W_cam = pose(R_W_cam, CAM_POSITION)
    grasps = draw_grasps()
    hands = [gpd_hand(g) for g in grasps]
    files = {}
    worst = {}

    # ---- GPD 2.x hands text ------------------------------------------------------------
    write_gpd_hands_2x(P("gpd_hands.txt"), hands)
    rows = read_csv_floats(P("gpd_hands.txt"), 13)
    out = []
    for i, r in enumerate(rows):
        pos, ax, ap, bn, w = r[0:3], r[3:6], r[6:9], r[9:12], r[12]
        lt, rt, lb = gpd_fingers(pos, ap, bn, ax)
        e = entry(i, 0.5 * (lt + rt), lt - lb, rt - lt, None, w, T_W_cam)
        out.append(e)
        # hand pose as an importer builds it: columns [approach, binormal, axis] re-orthonormalised
        a = unit(ap); b = unit(bn - np.dot(bn, a) * a)
        worst.setdefault("gpd_hands.txt", []).append(
            check_hand_to_tcp(pose(np.column_stack([a, b, np.cross(a, b)]), pos), T_HG_GPD, e, 1e-6))
        assert np.abs(np.array(e["fingertip_midpoint"]) - grasps[i]["midpoint"]).max() < 2e-6
    files["gpd_hands.txt"] = out

    # ---- GPD 1.x hands text (16 numbers) ------------------------------------------------
    write_gpd_hands_1x(P("gpd_hands_1x.txt"), hands)
    rows = read_csv_floats(P("gpd_hands_1x.txt"), 16)
    out = []
    for i, r in enumerate(rows):
        bottom, surface, ax, ap, bn, w = r[0:3], r[3:6], r[6:9], r[9:12], r[12:15], r[15]
        lt, rt, lb = gpd_fingers(bottom, ap, bn, ax)
        e = entry(i, 0.5 * (lt + rt), lt - lb, rt - lt, None, w, T_W_cam,
                  surface=lst(surface))
        out.append(e)
        worst.setdefault("gpd_hands_1x.txt", []).append(check_hand_to_tcp(
            pose(np.column_stack([ap, bn, ax]), bottom), T_HG_GPD, e, 1e-12))
        assert np.abs(np.array(e["fingertip_midpoint"]) - grasps[i]["midpoint"]).max() < 1e-12
    files["gpd_hands_1x.txt"] = out

    # ---- gpd_ros GraspConfigList: rosbridge JSON, ros2 echo YAML, scalar variant --------
    write_gpd_json(P("gpd_grasp_config_list.json"), hands)
    write_gpd_yaml(P("gpd_grasp_config_list_plain.yaml"), hands)
    write_gpd_yaml(P("gpd_grasp_config_list_scalars.yaml"), hands, scalars_as_numbers=True)
    msg = json.load(open(P("gpd_grasp_config_list.json")))
    y1 = read_yaml_grasps(P("gpd_grasp_config_list_plain.yaml"))
    y2 = read_yaml_grasps(P("gpd_grasp_config_list_scalars.yaml"))
    xyz = lambda d: np.array([d["x"], d["y"], d["z"]])
    out = []
    for i, gc in enumerate(msg["grasps"]):
        for k in ("position", "approach", "binormal", "axis", "sample"):
            assert y1[i][k] == gc[k] and y2[i][k] == gc[k]
        assert y1[i]["width"] == gc["width"] and y2[i]["width"] == gc["width"]["data"]
        assert y1[i]["score"] == gc["score"] and y2[i]["score"] == gc["score"]["data"]
        pos, ap, bn, ax = (xyz(gc[k]) for k in ("position", "approach", "binormal", "axis"))
        lt, rt, lb = gpd_fingers(pos, ap, bn, ax)
        e = entry(i, 0.5 * (lt + rt), lt - lb, rt - lt, gc["score"]["data"],
                  gc["width"]["data"], T_W_cam, sample=lst(xyz(gc["sample"])))
        out.append(e)
        worst.setdefault("gpd_grasp_config_list", []).append(check_hand_to_tcp(
            pose(np.column_stack([ap, bn, ax]), pos), T_HG_GPD, e, 1e-12))
    for name in ("gpd_grasp_config_list.json", "gpd_grasp_config_list_plain.yaml",
                 "gpd_grasp_config_list_scalars.yaml"):
        files[name] = out

    # ---- GraspNet-1Billion GraspGroup arrays ---------------------------------------------
    # [score, width, height, depth, R (row-major 3x3), t, object_id] (grasp.py:19-23, :120,
    # :143, :166); R = [approach, closing, height] (utils.py:484-514); t = the point `depth`
    # behind the fingertips along approach.
    object_ids = [3, 7, 3, 7, 7, 3]
    arr = np.zeros((N, 17))
    for i, g in enumerate(grasps):
        R = np.column_stack([g["approach"], g["closing"], np.cross(g["approach"], g["closing"])])
        t = g["midpoint"] - g["depth"] * g["approach"]
        arr[i] = np.concatenate([[g["score"], g["width"], GN_GRASP_HEIGHT, g["depth"]],
                                 R.reshape(-1), t, [object_ids[i]]])
    for name, dtype in (("graspnet_f32.npy", np.float32), ("graspnet_f64.npy", np.float64)):
        np.save(P(name), arr.astype(dtype))      # GraspGroup.save_npy (grasp.py:451-457)
        a = np.load(P(name)).astype(np.float64)
        assert a.shape == (N, 17) and np.load(P(name)).dtype == dtype
        out = []
        for i, r in enumerate(a):
            score, width, height, depth = r[0:4]
            R, t, oid = r[4:13].reshape(3, 3), r[13:16], r[16]
            lt, rt, lb = graspnet_tips(t, R, width, depth)
            e = entry(i, 0.5 * (lt + rt), lt - lb, rt - lt, score, width, T_W_cam,
                      object_id=int(oid), depth=float(depth), height=float(height),
                      hand_to_tcp=mat(T_HG_graspnet(depth)))
            out.append(e)
            Rn = np.linalg.svd(R)[0] @ np.linalg.svd(R)[2]   # importer-side orthonormalisation
            worst.setdefault(name, []).append(check_hand_to_tcp(
                pose(Rn, t), T_HG_graspnet(depth), e, 1e-6 if dtype == np.float32 else 1e-12))
        files[name] = out

    # ---- Contact-GraspNet npz ---------------------------------------------------------------
    thickness = np.array([min(g["width"], CGN_GRIPPER_WIDTH - CGN_EXTRA_OPENING) for g in grasps])
    contact = np.array([g["midpoint"] - thickness[i] / 2 * g["closing"]
                        for i, g in enumerate(grasps)])
    pred = np.array([cgn_build_6d_grasp(g["approach"], g["closing"], contact[i], thickness[i])
                     for i, g in enumerate(grasps)]).astype(np.float32)
    scores = np.array([g["score"] for g in grasps], dtype=np.float32)
    cpts = contact.astype(np.float32)
    # contact_grasp_estimator.py:206
    openings = np.minimum(thickness + CGN_EXTRA_OPENING, CGN_GRIPPER_WIDTH).astype(np.float32)
    seg_a, seg_b = np.uint8(5), np.uint8(9)   # np.unique(segmap[segmap>0]) elements
    rows_a, rows_b = np.array([1, 2, 4]), np.array([0, 3, 5])
    full = lambda x: {-1: x}
    segd = lambda x: {seg_a: x[rows_a], seg_b: x[rows_b]}
    both = lambda x: {-1: x, seg_a: x[rows_a]}
    savez(P("contact_graspnet.npz"), pred_grasps_cam=both(pred), scores=both(scores),
          contact_pts=both(cpts), gripper_openings=both(openings))
    savez(P("contact_graspnet_inference_full.npz"), pred_grasps_cam=full(pred),
          scores=full(scores), contact_pts=full(cpts))
    savez(P("contact_graspnet_inference_segments.npz"), pred_grasps_cam=segd(pred),
          scores=segd(scores), contact_pts=segd(cpts))
    for name in ("contact_graspnet.npz", "contact_graspnet_inference_full.npz",
                 "contact_graspnet_inference_segments.npz"):
        z = np.load(P(name), allow_pickle=True)
        d = {k: z[k].item() for k in z.files}
        assert list(z.files)[:3] == ["pred_grasps_cam", "scores", "contact_pts"]
        source_rows = {-1: np.arange(N), int(seg_a): rows_a, int(seg_b): rows_b}
        out = []
        for key in d["pred_grasps_cam"]:
            Ts = d["pred_grasps_cam"][key]
            assert Ts.dtype == np.float32 and Ts.shape[1:] == (4, 4)
            for j in range(len(Ts)):
                T = Ts[j].astype(np.float64)
                c = d["contact_pts"][key][j].astype(np.float64)
                lc, rc, lt, rt = cgn_finger_points(T)
                mid = 0.5 * (lc + rc)                     # the contact line's midpoint
                x = unit(rc - lc) * -1.0                  # closing = +x (left=+x side, right=-x)
                th = 2.0 * float(np.dot(mid - c, x))      # build_6d_grasp, inverted
                mate = c + th * x
                assert np.abs(0.5 * (c + mate) - mid).max() < 2e-7    # contact lies on the line
                op = d.get("gripper_openings", {}).get(key)
                e = entry(j, mid, T[:3, 2], x, d["scores"][key][j],
                          None if op is None else op[j], T_W_cam,
                          grasp=source_rows[int(key)][j], segment=int(key),
                          contact_point=lst(c), mate_point=lst(mate), thickness=th,
                          tip_midpoint=lst(0.5 * (lt + rt)))
                out.append(e)
                Rn = np.linalg.svd(T[:3, :3])[0] @ np.linalg.svd(T[:3, :3])[2]
                worst.setdefault(name, []).append(
                    check_hand_to_tcp(pose(Rn, T[:3, 3]), T_HG_CGN, e, 1e-6))
        files[name] = out

    # Every file encodes the same N physical grasps: each format's TCP must be the drawn one.
    for name, entries in files.items():
        tol = TOLERANCE[name]
        for e in entries:
            g = grasps[e["grasp"]]
            assert np.abs(np.array(e["fingertip_midpoint"]) - g["midpoint"]).max() < tol["position_m"], name
            assert np.abs(np.array(e["approach"]) - g["approach"]).max() < tol["direction"], name
            assert np.abs(np.array(e["closing"]) - g["closing"]).max() < tol["direction"], name

    # ---- expected.json ----------------------------------------------------------------------
    expected = {
        "generator": {
            "script": "tests/data/grasps/upstream/make_fixtures.py",
            "seed": SEED,
            "numpy": np.__version__,
            "python": sys.version.split()[0],
        },
        "tcp_rule": "origin = fingertip midpoint of the upstream gripper model; z = approach; "
                    "y = closing; x = y × z. closing points from the -binormal finger to the "
                    "+binormal finger (GPD), from the -y finger to the +y finger (GraspNet), "
                    "from the contact point to its mate, +x (Contact-GraspNet)",
        "T_W_cam": {"position": CAM_POSITION, "quaternion_xyzw": CAM_QUAT_XYZW,
                    "matrix": mat(T_W_cam)},
        "frames": {"file": "camera (every file's numbers are in the camera frame)",
                   "world": "T_W_cam · file"},
        "hand_to_tcp": {
            "gpd": mat(T_HG_GPD),
            "graspnet": "per row: [[0,0,1,depth],[0,1,0,0],[-1,0,0,0],[0,0,0,1]] (entry.hand_to_tcp)",
            "contact_graspnet": mat(T_HG_CGN),
        },
        "gpd_hand_geometry": {"finger_width": GPD_FINGER_WIDTH,
                              "hand_outer_diameter": GPD_HAND_OUTER_DIAMETER,
                              "hand_depth": GPD_HAND_DEPTH, "hand_height": GPD_HAND_HEIGHT,
                              "init_bite": GPD_INIT_BITE},
        "tolerance": {name: TOLERANCE[name] for name in files},
        "max_hand_to_tcp_error": {k: float(max(v)) for k, v in worst.items()},
        "files": files,
    }
    with open(P("expected.json"), "w", newline="\n") as f:
        f.write(dump_json(expected) + "\n")
    for k, v in worst.items():
        print(f"{k:45s} max |T_file_hand·T_HG - T_file_tcp| = {max(v):.2e}")


if __name__ == "__main__":
    main()
