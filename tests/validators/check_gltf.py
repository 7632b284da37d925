#!/usr/bin/env python3
"""Checks robot.glb of a build folder against the build's other artifacts.

Usage: check_gltf.py BUILD. Prints one JSON object; exits non-zero with the reason on
stderr when a check fails. Used by tests/report.rs.

- trimesh loads the file, and every mesh of an assembled part has the volume of its
  STL (meshes/<part>.stl, read by trimesh too), in m³ against mm³.
- The link nodes are the URDF's links (robot.urdf, read by yourdfpy): every node that
  is not a mesh or `robot` names a URDF link, and every URDF link is a node or the
  intermediate link of a two-hinge joint.
- The first animation replays controls.csv (its per-hinge form, export.actuators = "joints"): the glTF's node tree, posed at each
  sample of the animation (glTF's own TRS rules, computed here), puts every link
  where yourdfpy's forward kinematics of robot.urdf puts it for that row's joint
  angles. For the arm, whose controls are cable lengths, the skinned cable tubes
  posed at each sample are as long as controls.csv says, within the guides' corner
  cutting.
"""
import csv
import json
import math
import os
import struct
import sys

import numpy as np


def fail(msg):
    print(msg, file=sys.stderr)
    sys.exit(1)


def read_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        fail(f"{path}: not a glTF 2.0 binary of {len(data)} bytes")
    n, kind = struct.unpack_from("<I4s", data, 12)
    doc = json.loads(data[20 : 20 + n])
    m, kind2 = struct.unpack_from("<I4s", data, 20 + n)
    if kind != b"JSON" or kind2 != b"BIN\0":
        fail("chunks are not JSON then BIN")
    return doc, data[28 + n : 28 + n + m]


COMPONENTS = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def accessor(doc, bin_, i):
    a = doc["accessors"][i]
    v = doc["bufferViews"][a["bufferView"]]
    dt = np.dtype(COMPONENTS[a["componentType"]])
    w = WIDTH[a["type"]]
    start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    arr = np.frombuffer(bin_, dtype=dt, count=a["count"] * w, offset=start).reshape(a["count"], w)
    if a.get("normalized"):
        arr = arr.astype(np.float64) / np.iinfo(dt).max
    return arr.astype(np.float64)


def quat_matrix(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def trs(node, rotation=None):
    m = np.eye(4)
    r = rotation if rotation is not None else node.get("rotation", [0, 0, 0, 1])
    m[:3, :3] = quat_matrix(r) @ np.diag(node.get("scale", [1, 1, 1]))
    m[:3, 3] = node.get("translation", [0, 0, 0])
    return m


def world_matrices(doc, rotations):
    """Every node's global matrix, with the rotations of `rotations` (node → quaternion)."""
    parent = {}
    for i, n in enumerate(doc["nodes"]):
        for c in n.get("children", []):
            parent[c] = i
    out = {}

    def world(i):
        if i not in out:
            local = trs(doc["nodes"][i], rotations.get(i))
            out[i] = world(parent[i]) @ local if i in parent else local
        return out[i]

    for i in range(len(doc["nodes"])):
        world(i)
    return out


def clip_poses(doc, bin_, clip):
    """Per sample of an animation: node → quaternion."""
    anim = doc["animations"][clip]
    samples = None
    per_node = {}
    for ch in anim["channels"]:
        s = anim["samplers"][ch["sampler"]]
        times = accessor(doc, bin_, s["input"])[:, 0]
        out = accessor(doc, bin_, s["output"])
        if ch["target"]["path"] != "rotation" or len(out) != len(times):
            fail(f"animation {anim.get('name')}: unexpected channel {ch}")
        per_node[ch["target"]["node"]] = out
        samples = times
    return samples, [{n: q[j] for n, q in per_node.items()} for j in range(len(samples))]


def read_controls(build):
    with open(os.path.join(build, "controls.csv")) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


def volumes(build, doc):
    import trimesh

    scene = trimesh.load(os.path.join(build, "robot.glb"), force="scene")
    checked = {}
    for mesh in doc["meshes"]:
        name = mesh["name"]
        part = name.rsplit(" ", 1)[0] if name.rsplit(" ", 1)[-1].isdigit() else name
        stl = os.path.join(build, "meshes", part + ".stl")
        if mesh["primitives"][0].get("mode", 4) != 4 or not os.path.exists(stl):
            continue
        geom = scene.geometry.get(name)
        if geom is None:
            fail(f"trimesh did not load mesh {name!r} (it has {sorted(scene.geometry)})")
        v_glb = geom.volume * 1e9
        v_stl = trimesh.load(stl).volume
        if abs(v_glb - v_stl) > 1e-4 * abs(v_stl):
            fail(f"{name}: volume {v_glb:.3f} mm³ in robot.glb, {v_stl:.3f} mm³ in {part}.stl")
        checked[name] = round(v_stl, 3)
    return checked


def link_names(build, doc):
    import yourdfpy

    robot = yourdfpy.URDF.load(os.path.join(build, "robot.urdf"), load_meshes=False, build_scene_graph=False)
    urdf_links = set(robot.link_map)
    meshes = {n["name"] for n in doc["nodes"] if "mesh" in n}
    nodes = [n["name"] for n in doc["nodes"] if "mesh" not in n and n["name"] != "robot"]
    stray = [n for n in nodes if n not in urdf_links]
    if stray:
        fail(f"nodes that are not URDF links: {stray[:5]}")
    missing = [l for l in urdf_links if l not in nodes and not l.endswith("_u")]
    if missing:
        fail(f"URDF links without a node: {sorted(missing)[:5]}")
    return robot, nodes, meshes


def axis_angle(axis, q):
    """The rotation by q about a unit axis (Rodrigues)."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + math.sin(q) * k + (1 - math.cos(q)) * (k @ k)
    return m


def urdf_frames(robot, root, q):
    """Every link's frame relative to `root` by the URDF's joints (origin, then the
    rotation about the joint axis), walked from the root outwards."""
    frames = {root: np.eye(4)}
    pending = list(robot.robot.joints)
    while pending:
        rest = []
        for jt in pending:
            if jt.parent not in frames:
                rest.append(jt)
                continue
            origin = jt.origin if jt.origin is not None else np.eye(4)
            turn = axis_angle(jt.axis, q.get(jt.name, 0.0)) if jt.type in ("revolute", "continuous") else np.eye(4)
            frames[jt.child] = frames[jt.parent] @ origin @ turn
        if len(rest) == len(pending):
            break
        pending = rest
    return frames


def replay_controls(build, doc, bin_, robot, nodes):
    """The link frames of the first animation against the URDF's forward kinematics."""
    header, rows = read_controls(build)
    times, poses = clip_poses(doc, bin_, 0)
    if len(times) != len(rows) + 1:
        fail(f"the animation has {len(times)} samples, controls.csv {len(rows)} rows (+1 closing the loop)")
    if np.max(np.abs(times[:-1] - rows[:, 0])) > 1e-5:
        fail("the animation's sample times are not controls.csv's")
    index = {doc["nodes"][i]["name"]: i for i in range(len(doc["nodes"]))}
    # The chain's root link is the `robot` node's child.
    robot_node = next(n for n in doc["nodes"] if n.get("name") == "robot")
    root = doc["nodes"][robot_node["children"][0]]["name"]
    # URDF joints, named as the MJCF actuators' targets (act_<joint> drives <joint>).
    joints = [h[len("act_"):] for h in header[1:]]
    worst = 0.0
    for j, row in enumerate(rows):
        frames = urdf_frames(robot, root, dict(zip(joints, row[1:])))
        world = world_matrices(doc, poses[j])
        base = np.linalg.inv(world[index[root]])
        for name in nodes:
            ours = base @ world[index[name]]
            theirs = frames[name]
            worst = max(worst, np.max(np.abs(ours[:3, :3] - theirs[:3, :3])), np.max(np.abs(ours[:3, 3] - theirs[:3, 3])))
    if worst > 2e-5:
        fail(f"the animation departs from the URDF's forward kinematics of controls.csv by {worst:.2e}")
    return worst


def replay_cables(build, doc, bin_):
    """The arm: the skinned cable tubes' lengths at each sample against controls.csv."""
    header, rows = read_controls(build)
    times, poses = clip_poses(doc, bin_, 0)
    node = next(n for n in doc["nodes"] if n.get("name") == "cables")
    skin = doc["skins"][node["skin"]]
    prim = doc["meshes"][node["mesh"]]["primitives"][0]
    pos = accessor(doc, bin_, prim["attributes"]["POSITION"])
    jnt = accessor(doc, bin_, prim["attributes"]["JOINTS_0"]).astype(int)
    wts = accessor(doc, bin_, prim["attributes"]["WEIGHTS_0"])
    ibm = accessor(doc, bin_, skin["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    tris = accessor(doc, bin_, prim["indices"])[:, 0].astype(int).reshape(-1, 3)
    # A tube is rings of SIDES vertices, one per site; triangles join ring k to k + 1
    # within a cable and never across cables.
    sides = 6
    rings = len(pos) // sides
    joined = set()
    for t in tris:
        r = sorted({v // sides for v in t})
        if len(r) == 2 and r[1] == r[0] + 1:
            joined.add(r[0])
    cables, cur = [], [0]
    for r in range(1, rings):
        if r - 1 in joined:
            cur.append(r)
        else:
            cables.append(cur)
            cur = [r]
    cables.append(cur)
    if len(cables) != len(header) - 1:
        fail(f"{len(cables)} cable tubes, {len(header) - 1} cables in controls.csv")
    worst = 0.0
    hom = np.c_[pos, np.ones(len(pos))]
    for j, row in enumerate(rows):
        world = world_matrices(doc, poses[j])
        mats = np.array([world[n] @ ibm[k] for k, n in enumerate(skin["joints"])])
        posed = sum(wts[:, k, None] * np.einsum("vij,vj->vi", mats[jnt[:, k]], hom) for k in range(4))[:, :3]
        centres = posed.reshape(rings, sides, 3).mean(axis=1)
        for c, ring_ids in enumerate(cables):
            length = sum(np.linalg.norm(centres[b] - centres[a]) for a, b in zip(ring_ids, ring_ids[1:]))
            worst = max(worst, abs(length - row[1 + c]))
    # The guides sit just either side of every joint, so the cable cuts each kink's
    # corner by about ε·α²/4: well under a millimetre.
    if worst > 1e-3:
        fail(f"a cable's length departs from controls.csv by {worst * 1e3:.3f} mm")
    return worst


def main():
    build = sys.argv[1]
    doc, bin_ = read_glb(os.path.join(build, "robot.glb"))
    result = {"volumes_mm3": volumes(build, doc)}
    robot, nodes, meshes = link_names(build, doc)
    result["links"] = len(nodes)
    result["meshes"] = sorted(meshes)
    result["animations"] = [a["name"] for a in doc.get("animations", [])]
    if doc.get("animations"):
        if any(n.get("name") == "cables" for n in doc["nodes"]):
            result["cable_length_error_m"] = replay_cables(build, doc, bin_)
        else:
            result["fk_error"] = replay_controls(build, doc, bin_, robot, nodes)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
