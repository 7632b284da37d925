#!/usr/bin/env python3
"""Experiment (not a test): the converged crawling speed of a planar snakec build in
MuJoCo under variants of its MJCF, the experiments behind docs/mujoco.md.

Usage: python bench/mujoco_variants.py BUILD [--periods 10] [variants...]

BUILD is a `snakec build` folder of a planar design. Use --set export.actuators="joints"
for --reroot and --mirror, which need one actuator per hinge. Variants apply in this
order:
  --strip            take out the pitch hinges and the pairs' solref: the old rigid chain
                     with MuJoCo's default contacts
  --sub RE REPL      a regex substitution on the XML (repeatable), e.g.
                     --sub 'condim="3"' 'condim="3" solref="0.005 1"'
  --pitch K          add a pitch hinge of stiffness K (N m/rad) beside every yaw hinge
                     (0: free), with the yaw hinge's damping and armature
  --planar           replace the free root by x, y, z slides and a yaw hinge: no pitch
                     or roll of the whole body
  --reroot           the same robot with its kinematic tree rooted at the head link
  --opt NAME VALUE   an mjOption field (repeatable), e.g. --opt solver 0
  --dt S             the time step
  --mirror           play the hinge columns head to tail (the drive mirrored in s)
Prints one JSON line: the COM speed and the direction of travel relative to the
heading over the last half of the periods, whole periods, as the serpentine model's
summary measures them (heading: the length-weighted mean link direction).
"""
import argparse
import json
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import run_mujoco  # noqa: E402

INT_OPTIONS = ("iterations", "ls_iterations", "noslip_iterations", "solver", "integrator", "cone")


def key_values(xml):
    return re.search(r'qpos="([^"]*)"', xml).group(1).split()


def set_key(xml, values):
    return re.sub(r'qpos="[^"]*"', 'qpos="' + " ".join(values) + '"', xml, count=1)


def strip(xml):
    """The chain without its pitch hinges (their keyframe zeros too) and solref."""
    if "_pitch" in xml:
        v = key_values(xml)
        xml = set_key(xml, v[:7] + v[7::2])
        xml = re.sub(r'\s*<joint name="[^"]*_pitch"[^>]*/>', "", xml)
    return re.sub(r' solref="[^"]*"', "", xml)


def add_pitch(xml, k):
    """A pitch hinge of stiffness k beside every yaw hinge, flat in the keyframe."""
    def add(mo):
        return mo.group(0) + '<joint name="%s_pitch" type="hinge" axis="0 1 0" stiffness="%s" damping="%s" armature="%s"/>' % (
            mo.group(1), k, mo.group(2), mo.group(3))
    xml = re.sub(r'<joint name="(j\d+)" type="hinge" axis="0 0 -1" [^>]*damping="([^"]*)" armature="([^"]*)"/>', add, xml)
    v = key_values(xml)
    return set_key(xml, v[:7] + [x for q in v[7:] for x in (q, "0")])


def planar_root(xml):
    """Slides x, y, z and a yaw hinge instead of the free joint."""
    xml = xml.replace('<freejoint name="root"/>', '<joint name="rx" type="slide" axis="1 0 0"/>'
                      '<joint name="ry" type="slide" axis="0 1 0"/><joint name="rz" type="slide" axis="0 0 1"/>'
                      '<joint name="ryaw" type="hinge" axis="0 0 1"/>')
    v = key_values(xml)
    w, z = float(v[3]), float(v[6])
    return set_key(xml, v[:3] + [repr(2 * math.atan2(z, w))] + v[7:])


def reroot(xml):
    """The same robot (a yaw-only chain with one general actuator per hinge) with the
    free joint on the head link and the bodies nested from head to tail. A link frame
    turned by pi about z points back along the body; the relative turn of a hinge seen
    from the other side is the same angle about the opposite axis."""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    root = ET.fromstring(xml)
    opt = root.find("option").attrib
    pair = root.find("contact").find("pair").attrib
    acts = {a.get("joint"): a.attrib for a in root.find("actuator")}
    links = []
    for b in range(1, m.nbody):
        g = m.body_geomadr[b]
        links.append(dict(name=mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b), len=2 * m.geom_size[g][1],
                          r=m.geom_size[g][0], mass=m.body_mass[b], inertia=m.body_inertia[b]))
    hinges = []
    for j in range(1, m.njnt):
        a = m.jnt_dofadr[j]
        hinges.append(dict(name=mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j), k=m.jnt_stiffness[j],
                           c=m.dof_damping[a], arm=m.dof_armature[a], rng=m.jnt_range[j], q=d.qpos[m.jnt_qposadr[j]]))
    head = m.nbody - 1
    R = d.xmat[head].reshape(3, 3) @ np.diag([-1.0, -1.0, 1.0])
    pos = d.xpos[head] + d.xmat[head].reshape(3, 3) @ np.array([links[-1]["len"], 0, 0])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, R.flatten())
    g = lambda x: repr(float(x))
    f = lambda xs: " ".join(g(x) for x in xs)
    out = [f'<mujoco model="rerooted"><compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
           f'<option timestep="{opt["timestep"]}" gravity="{opt["gravity"]}" integrator="{opt["integrator"]}" cone="elliptic"/>',
           '<default><geom contype="0" conaffinity="0"/></default><worldbody>',
           '<geom name="floor" type="plane" size="5 5 0.05"/>']
    for i in range(len(links) - 1, -1, -1):
        l = links[i]
        if i == len(links) - 1:
            out.append(f'<body name="{l["name"]}" pos="{f(pos)}" quat="{f(quat)}"><freejoint name="root"/>')
        else:
            h = hinges[i]
            out.append(f'<body name="{l["name"]}" pos="{g(links[i + 1]["len"])} 0 0">')
            out.append(f'<joint name="{h["name"]}" type="hinge" axis="0 0 1" range="{f(h["rng"])}" stiffness="{g(h["k"])}" '
                       f'damping="{g(h["c"])}" armature="{g(h["arm"])}"/>')
        out.append(f'<inertial pos="{g(l["len"] / 2)} 0 0" mass="{g(l["mass"])}" diaginertia="{f(l["inertia"])}"/>')
        out.append(f'<geom name="{l["name"]}" type="capsule" fromto="0 0 0 {g(l["len"])} 0 0" size="{g(l["r"])}"/>')
    out.append("</body>" * len(links) + "</worldbody><contact>")
    extra = "".join(f' {k}="{v}"' for k, v in pair.items() if k not in ("geom1", "geom2"))
    out += [f'<pair geom1="{l["name"]}" geom2="floor"{extra}/>' for l in links]
    out.append("</contact><actuator>")
    for h in hinges:
        a = acts[h["name"]]
        out.append(f'<general name="{a["name"]}" joint="{h["name"]}" gaintype="fixed" biastype="affine" '
                   f'gainprm="{a["gainprm"]}" biasprm="{a["biasprm"]}" ctrlrange="{a["ctrlrange"]}"/>')
    q = list(pos) + list(quat) + [hinges[i]["q"] for i in range(len(hinges) - 1, -1, -1)]
    out.append(f'</actuator><keyframe><key name="start" qpos="{f(q)}"/></keyframe></mujoco>')
    return "\n".join(out)


def heading(d, bodies, lengths):
    angles = np.unwrap([math.atan2(d.xmat[b][3], d.xmat[b][0]) for b in bodies])
    return float(np.dot(angles, lengths) / np.sum(lengths))


def run(build, a):
    xml = open(os.path.join(build, "robot.mjcf.xml")).read()
    if a.strip:
        xml = strip(xml)
    for pat, rep in a.sub:
        xml = re.sub(pat, rep, xml)
    if a.pitch is not None:
        xml = add_pitch(xml, a.pitch)
    if a.planar:
        xml = planar_root(xml)
    if a.reroot:
        xml = reroot(xml)
    m = mujoco.MjModel.from_xml_string(xml)
    if a.dt:
        m.opt.timestep = a.dt
    for k, v in a.opt:
        setattr(m.opt, k, int(v) if k in INT_OPTIONS else float(v))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    times, table, period = run_mujoco.load_controls(os.path.join(build, "controls.csv"), m)
    if a.mirror:
        table = table[:, ::-1]
    bodies = list(range(1, m.nbody))
    lengths = np.array([2 * m.geom_size[m.body_geomadr[b]][1] for b in bodies])
    mujoco.mj_forward(m, d)
    steps = int(round(period / m.opt.timestep))
    starts = [(d.subtree_com[1][:2].copy(), heading(d, bodies, lengths))]
    for _ in range(a.periods):
        for _ in range(steps):
            d.ctrl[:] = run_mujoco.control_at(d.time, times, table, period)
            mujoco.mj_step(m, d)
        starts.append((d.subtree_com[1][:2].copy(), heading(d, bodies, lengths)))
    n = a.periods
    (p0, h0), (p1, h1) = starts[n // 2], starts[n]
    move = p1 - p0
    rel = math.atan2(move[1], move[0]) - 0.5 * (h0 + h1)
    return {"speed_m_per_s": float(np.linalg.norm(move)) / ((n - n // 2) * period),
            "travel_vs_heading_deg": math.degrees((rel + math.pi) % (2 * math.pi) - math.pi),
            "unstable": bool(run_mujoco.unstable(d))}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build")
    ap.add_argument("--periods", type=int, default=10)
    ap.add_argument("--strip", action="store_true")
    ap.add_argument("--sub", nargs=2, action="append", default=[])
    ap.add_argument("--pitch", type=float)
    ap.add_argument("--planar", action="store_true")
    ap.add_argument("--reroot", action="store_true")
    ap.add_argument("--opt", nargs=2, action="append", default=[])
    ap.add_argument("--dt", type=float)
    ap.add_argument("--mirror", action="store_true")
    a = ap.parse_args()
    print(json.dumps(run(a.build, a)))


if __name__ == "__main__":
    main()
