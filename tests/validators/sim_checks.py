#!/usr/bin/env python3
"""Checks of snakec's simulator exports with the real tools (MuJoCo, PyBullet).

Each subcommand takes a build folder and prints one JSON object; it exits non-zero
when a check fails, with the reason on stderr. Used by tests/sim_export.rs.

  load BUILD            only load robot.mjcf.xml and report its size
  mjcf BUILD            load robot.mjcf.xml, check masses/inertias, play controls.csv
                        for 10 s, require a finite and bounded state
  urdf BUILD [--fixed]  parse robot.urdf (positive masses, A+B>=C), load it in PyBullet
                        with its inertias, hold the t=0 targets under POSITION_CONTROL
                        with the URDF's velocity limits for 2 s, require no blow-up
  travel BUILD [--mirror]
                        play controls.csv (mirrored: hinge angles negated, or air paths
                        1..4 played as 3, 4, 1, 2, which swaps every half-module's left
                        and right chambers) for 10 s and integrate the COM velocity along
                        the tail-to-head direction: > 0 means it moved towards its head
  speed BUILD [--periods N]
                        play controls.csv for N periods (default 12) and report the COM
                        speed and the direction of travel relative to the body's heading
                        (the length-weighted mean link direction) over the last half of
                        them, whole periods, as the serpentine model's summary does
  track BUILD           hinge angles MuJoCo reaches from controls.csv: every 8th row
                        held without gravity or contacts until settled ("static"), and
                        every row of the 3rd period played on the floor ("dynamic")
  tendons BUILD POSES   set static arm poses (JSON list of {bend:[rad], direction:[rad]})
                        kinematically and report MuJoCo's tendon lengths
  spiral BUILD --bend RAD --length M --twist RAD --sections N
                        hold the t=0 actuation without gravity or contacts, let it
                        settle, and compare section-midpoint distances from the central
                        axis with the PCC model computed here
"""
import argparse
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))


def fail(msg):
    print(msg, file=sys.stderr)
    sys.exit(1)


def load(build):
    import mujoco

    m = mujoco.MjModel.from_xml_path(os.path.join(build, "robot.mjcf.xml"))
    print(json.dumps({"bodies": m.nbody - 1, "dofs": m.nv}))


def mjcf(build):
    import mujoco
    import run_mujoco

    m = mujoco.MjModel.from_xml_path(os.path.join(build, "robot.mjcf.xml"))
    for b in range(1, m.nbody):
        a, bb, c = sorted(m.body_inertia[b])
        if m.body_mass[b] < mujoco.mjMINVAL or a + bb < c * (1 - 1e-9):
            fail(f"body {b}: implausible mass {m.body_mass[b]} or inertia {m.body_inertia[b]}")
    _, traj, finite = run_mujoco.run(build, 10.0)
    if not finite:
        fail("MuJoCo went unstable (NaN or huge accelerations, after which it resets the state) or the state became non-finite")
    com = np.array([p[1:] for p in traj])
    drift = float(np.max(np.linalg.norm(com - com[0], axis=1)))
    if drift > 5.0:
        fail(f"COM wandered {drift} m in 10 s")
    print(json.dumps({"bodies": m.nbody - 1, "dofs": m.nv, "actuators": m.nu, "seconds": traj[-1][0], "max_com_drift": drift}))


def urdf(build, fixed):
    import pybullet as p

    path = os.path.join(build, "robot.urdf")
    root = ET.parse(path).getroot()
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = float(inertial.find("mass").get("value"))
        i = inertial.find("inertia")
        a, b, c = sorted(float(i.get(k)) for k in ("ixx", "iyy", "izz"))
        if not mass > 0 or a + b < c * (1 - 1e-9) or a <= 0:
            fail(f"link {link.get('name')}: mass {mass}, inertia {a, b, c}")
    cid = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, -9.81)
        plane = p.createCollisionShape(p.GEOM_PLANE)
        p.createMultiBody(0, plane)
        try:
            body = p.loadURDF(path, basePosition=[0, 0, 0.05], flags=p.URDF_USE_INERTIA_FROM_FILE, useFixedBase=fixed)
        except p.error as e:
            fail(f"PyBullet could not load the URDF: {e}")
        # Hold the pose of the first row of controls.csv (hinge targets act_<joint>, or
        # the air paths' pressures turned into them).
        with open(os.path.join(build, "controls.csv")) as f:
            head = f.readline().strip().split(",")
            row = [float(x) for x in f.readline().split(",")]
        target = dict(zip(head, row))
        sim = json.load(open(os.path.join(build, "simulator.json")))
        if "air_paths" in sim:
            # Path pressures (kPa) to hinge targets by the sidecar's linear map.
            ap = sim["air_paths"]
            q = np.zeros(len(ap["hinges"]))
            for path, gains in ap["rad_per_kpa"].items():
                q += target[path] * np.array(gains)
            target = {"act_" + h: float(v) for h, v in zip(ap["hinges"], q)}
        n = p.getNumJoints(body)
        for j in range(n):
            info = p.getJointInfo(body, j)
            vmax = info[11]
            if vmax <= 0:
                fail(f"joint {info[1]} has no velocity limit")
            q = target.get("act_" + info[1].decode(), 0.0)
            p.setJointMotorControl2(body, j, p.POSITION_CONTROL, targetPosition=q, force=info[10], maxVelocity=vmax)
        for _ in range(480):
            p.stepSimulation()
        pos, _ = p.getBasePositionAndOrientation(body)
        lin, ang = p.getBaseVelocity(body)
        states = [p.getJointState(body, j)[:2] for j in range(n)]
        vals = list(pos) + list(lin) + list(ang) + [x for s in states for x in s]
        if not all(math.isfinite(v) for v in vals):
            fail("PyBullet state became non-finite")
        if np.linalg.norm(pos) > 1.0 or np.linalg.norm(lin) > 5.0:
            fail(f"PyBullet blew up: base at {pos}, speed {lin}")
        print(json.dumps({"joints": n, "base": list(pos), "speed": float(np.linalg.norm(lin))}))
    finally:
        p.disconnect(cid)


def travel(build, seconds=10.0, mirror=False):
    import mujoco
    import run_mujoco

    m = mujoco.MjModel.from_xml_path(os.path.join(build, "robot.mjcf.xml"))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    times, table, period = run_mujoco.load_controls(os.path.join(build, "controls.csv"), m)
    mujoco.mj_forward(m, d)
    head, tail = m.nbody - 1, 1
    prev = d.subtree_com[1].copy()
    along = 0.0
    start = prev.copy()
    every = max(1, int(round(0.01 / m.opt.timestep)))
    for k in range(int(round(seconds / m.opt.timestep))):
        c = run_mujoco.control_at(d.time, times, table, period)
        # The mirror image of the drive, started from the keyframe's unmirrored pose:
        # a step of twice the command at t = 0.
        d.ctrl[:] = mirrored(m, c) if mirror else c
        mujoco.mj_step(m, d)
        if (k + 1) % every == 0:
            com = d.subtree_com[1].copy()
            h = d.xpos[head] - d.xpos[tail]
            h[2] = 0.0
            h /= np.linalg.norm(h)
            along += float(np.dot(com - prev, h))
            prev = com
    if run_mujoco.unstable(d) or not np.all(np.isfinite(d.qpos)):
        fail("MuJoCo went unstable (NaN or huge accelerations, after which it resets the state) or the state became non-finite")
    print(json.dumps({"towards_head": along, "displacement": float(np.linalg.norm((prev - start)[:2]))}))


def mirrored(m, c):
    """The left-right mirror of one control row: hinge angles negated, or for the four
    air paths the opposite path's pressure (paths k and k+2 feed opposite chambers of
    every half-module)."""
    names = [mujoco_name(m, i) for i in range(m.nu)]
    if names == ["path1", "path2", "path3", "path4"]:
        return c[[2, 3, 0, 1]]
    if any(n.startswith("path") for n in names):
        fail("no mirror image for these air paths")
    return -c


def mujoco_name(m, i):
    import mujoco

    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i)


def hinge_angles_now(m, d):
    import mujoco

    return [float(d.qpos[m.jnt_qposadr[j]]) for j in bending_hinges(m)]


def bending_hinges(m):
    """The hinges the drive bends: every hinge but the free pitch hinges (`*_pitch`)
    that let a planar snake's links rest on the floor."""
    import mujoco

    return [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
            and not mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j).endswith("_pitch")]


def track(build):
    import mujoco
    import run_mujoco

    path = os.path.join(build, "robot.mjcf.xml")
    times, _, period = run_mujoco.load_controls(os.path.join(build, "controls.csv"), mujoco.MjModel.from_xml_path(path))
    names = None
    # Static: the moments of the paths against the hinge springs alone.
    m = mujoco.MjModel.from_xml_path(path)
    m.opt.gravity[:] = 0
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    d = mujoco.MjData(m)
    _, table, _ = run_mujoco.load_controls(os.path.join(build, "controls.csv"), m)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in bending_hinges(m)]
    static = {}
    for i in range(0, len(times), 8):
        mujoco.mj_resetData(m, d)
        d.ctrl[:] = table[i]
        # Twenty damping time constants (hinge damping / stiffness) settle a hinge.
        tau = max(m.dof_damping[m.jnt_dofadr[j]] / m.jnt_stiffness[j] for j in range(m.njnt) if m.jnt_stiffness[j] > 0)
        for _ in range(int(20 * tau / m.opt.timestep) + 1):
            mujoco.mj_step(m, d)
        static[str(i)] = hinge_angles_now(m, d)
    # Dynamic: the design's drive on the floor, from the keyframe; the 3rd period.
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    dynamic = []
    steps = int(round(period / m.opt.timestep))
    marks = {2 * steps + int(round(i * steps / len(times))) for i in range(len(times))}
    for k in range(3 * steps):
        if k in marks:
            dynamic.append(hinge_angles_now(m, d))
        d.ctrl[:] = run_mujoco.control_at(d.time, times, table, period)
        mujoco.mj_step(m, d)
    if run_mujoco.unstable(d) or not np.all(np.isfinite(d.qpos)):
        fail("MuJoCo went unstable (NaN or huge accelerations, after which it resets the state) or the state became non-finite")
    print(json.dumps({"hinges": names, "static": static, "dynamic": dynamic}))


def mean_heading(m, d, bodies, lengths):
    """The body's heading: the length-weighted mean of the links' directions, unwrapped
    from tail to head (the serpentine model's mean tangent angle)."""
    angles = np.unwrap([math.atan2(d.xmat[b][3], d.xmat[b][0]) for b in bodies])
    return float(np.dot(angles, lengths) / np.sum(lengths))


def speed(build, periods):
    import mujoco
    import run_mujoco

    m = mujoco.MjModel.from_xml_path(os.path.join(build, "robot.mjcf.xml"))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    times, table, period = run_mujoco.load_controls(os.path.join(build, "controls.csv"), m)
    bodies = list(range(1, m.nbody))
    lengths = np.array([2 * m.geom_size[m.body_geomadr[b]][1] for b in bodies])
    mujoco.mj_forward(m, d)
    steps = int(round(period / m.opt.timestep))
    starts = [(d.subtree_com[1][:2].copy(), mean_heading(m, d, bodies, lengths))]
    for _ in range(periods):
        for _ in range(steps):
            d.ctrl[:] = run_mujoco.control_at(d.time, times, table, period)
            mujoco.mj_step(m, d)
        starts.append((d.subtree_com[1][:2].copy(), mean_heading(m, d, bodies, lengths)))
    if run_mujoco.unstable(d) or not np.all(np.isfinite(d.qpos)):
        fail("MuJoCo went unstable (NaN or huge accelerations, after which it resets the state) or the state became non-finite")
    (a, ha), (b, hb) = starts[periods // 2], starts[periods]
    span = (periods - periods // 2) * period
    move = b - a
    rel = math.atan2(move[1], move[0]) - 0.5 * (ha + hb)
    print(json.dumps({
        "speed_m_per_s": float(np.linalg.norm(move)) / span,
        "travel_vs_heading_deg": math.degrees((rel + math.pi) % (2 * math.pi) - math.pi),
        "periods": periods,
        "per_period_m_per_s": [float(np.linalg.norm(starts[i + 1][0] - starts[i][0])) / period for i in range(periods)],
    }))


def two_hinges(first_axis, alpha, phi):
    """Hinge angles (first, second) that send the child's x axis to a bend of alpha
    towards phi (measured from local y to local z), for z-then-y or y-then-z hinges."""
    t = np.array([math.cos(alpha), math.sin(alpha) * math.cos(phi), math.sin(alpha) * math.sin(phi)])
    if abs(first_axis[2]) > 0.5:  # Rz(a) Ry(b) x = (ca cb, sa cb, -sb)
        return math.atan2(t[1], t[0]), math.asin(max(-1.0, min(1.0, -t[2])))
    a = math.asin(max(-1.0, min(1.0, t[1])))  # Ry(b) Rz(a) x = (cb ca, sa, -sb ca)
    return math.atan2(-t[2], t[0]), a


def set_pose(m, d, bends, dirs, section_len, cap):
    import mujoco

    d.qpos[:] = 0
    mujoco.mj_forward(m, d)
    base = d.xpos[1].copy()
    secs = {}
    for j in range(m.njnt):
        b = m.jnt_bodyid[j]
        s = float(np.linalg.norm(d.xpos[b] - base))
        secs[j] = int(s // (section_len + 2 * cap))
    # Joints come in pairs on one body; K joints per section.
    per_sec = {}
    for j in range(m.njnt):
        per_sec.setdefault(secs[j], set()).add(m.jnt_bodyid[j])
    q = np.zeros(m.nq)
    j = 0
    while j < m.njnt:
        sec = secs[j]
        k = len(per_sec[sec])
        alpha = bends[sec] / k
        a, b = two_hinges(m.jnt_axis[j], alpha, dirs[sec])
        q[m.jnt_qposadr[j]] = a
        q[m.jnt_qposadr[j + 1]] = b
        j += 2
    d.qpos[:] = q
    mujoco.mj_forward(m, d)


def tendons(build, poses):
    import mujoco

    cables = json.load(open(os.path.join(build, "cables.json")))
    m = mujoco.MjModel.from_xml_path(os.path.join(build, "robot.mjcf.xml"))
    d = mujoco.MjData(m)
    out = []
    for pose in poses:
        set_pose(m, d, pose["bend"], pose["direction"], pose["section_length"], pose["endcap"])
        lengths = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TENDON, i): float(d.ten_length[i]) for i in range(m.ntendon)}
        out.append({c["name"]: {"mujoco": lengths[c["name"]], "section": c["section"], "angle_deg": c["angle_deg"], "offset": c["offset_m"]} for c in cables["cables"]})
    print(json.dumps(out))


def rot(axis, ang):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    x, y, z = axis
    c, s = math.cos(ang), math.sin(ang)
    C = 1 - c
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


def pcc_radius(bend, length, twist, sections):
    """Distance of each section midpoint from the central (screw) axis under PCC:
    section transform = arc(bend towards local y, length) then a twist about x."""
    k = bend / length

    def arc(u):
        th = k * u
        p = np.array([math.sin(th) / k, (1 - math.cos(th)) / k, 0.0])
        return rot([0, 0, 1], th), p

    R_arc, p_arc = arc(length)
    R_s = R_arc @ rot([1, 0, 0], twist)
    mids = []
    R, p = np.eye(3), np.zeros(3)
    for _ in range(sections):
        mids.append(p + R @ arc(length / 2)[1])
        p, R = p + R @ p_arc, R @ R_s
    return axis_distances(R_s, p_arc, mids)


def axis_distances(R, t, points):
    """Distances of points from the screw axis of x -> R x + t."""
    w, v = np.linalg.eig(R)
    u = np.real(v[:, np.argmin(np.abs(w - 1))])
    u /= np.linalg.norm(u)
    c, *_ = np.linalg.lstsq(np.eye(3) - R, t - np.dot(t, u) * u, rcond=None)
    out = []
    for q in points:
        r = q - c
        out.append(float(np.linalg.norm(r - np.dot(r, u) * u)))
    return out


def spiral(build, bend, length, twist, sections):
    import mujoco
    import run_mujoco

    m = mujoco.MjModel.from_xml_path(os.path.join(build, "robot.mjcf.xml"))
    m.opt.gravity[:] = 0
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    d = mujoco.MjData(m)
    times, table, period = run_mujoco.load_controls(os.path.join(build, "controls.csv"), m)
    d.ctrl[:] = table[0]
    # Start straight and let the actuators bend it.
    for _ in range(int(3.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
    if run_mujoco.unstable(d) or not np.all(np.isfinite(d.qpos)):
        fail("MuJoCo went unstable (NaN or huge accelerations, after which it resets the state) or the state became non-finite")

    def site(name):
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
        return d.site_xpos[i].copy(), d.site_xmat[i].reshape(3, 3).copy()

    # The screw taking section 2's start frame to section 3's, measured in MuJoCo.
    p2, R2 = site("arc2_start")
    p3, R3 = site("arc3_start")
    G = R3 @ R2.T
    t = p3 - G @ p2
    mids = [site(f"arc{i + 1}_mid")[0] for i in range(sections)]
    got = axis_distances(G, t, mids)
    want = pcc_radius(bend, length, twist, sections)
    print(json.dumps({"mujoco": got, "pcc": want}))


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("load", "mjcf"):
        sub.add_parser(name).add_argument("build")
    tr = sub.add_parser("travel")
    tr.add_argument("build")
    tr.add_argument("--mirror", action="store_true")
    sub.add_parser("track").add_argument("build")
    sp = sub.add_parser("speed")
    sp.add_argument("build")
    sp.add_argument("--periods", type=int, default=12)
    u = sub.add_parser("urdf")
    u.add_argument("build")
    u.add_argument("--fixed", action="store_true")
    t = sub.add_parser("tendons")
    t.add_argument("build")
    t.add_argument("poses")
    s = sub.add_parser("spiral")
    s.add_argument("build")
    for k in ("bend", "length", "twist"):
        s.add_argument("--" + k, type=float, required=True)
    s.add_argument("--sections", type=int, required=True)
    a = ap.parse_args()
    if a.cmd == "load":
        load(a.build)
    elif a.cmd == "mjcf":
        mjcf(a.build)
    elif a.cmd == "urdf":
        urdf(a.build, a.fixed)
    elif a.cmd == "travel":
        travel(a.build, mirror=a.mirror)
    elif a.cmd == "speed":
        speed(a.build, a.periods)
    elif a.cmd == "track":
        track(a.build)
    elif a.cmd == "tendons":
        tendons(a.build, json.loads(a.poses))
    else:
        spiral(a.build, a.bend, a.length, a.twist, a.sections)


if __name__ == "__main__":
    main()
