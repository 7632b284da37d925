"""A straightforward NumPy port of snakec's navigation environment (the §4.2.3 robot of
designs/nav2023.toml), for the side-by-side benchmark in bench/nav_env.py.

It is written the way a researcher would port the Rust code to Python: the same
model, the same numerics, NumPy arrays over the body's elements, and plain Python for
the scalar logic (Newton, BDF2, the drive). Every formula mirrors
crates/snakec-core/src/model/{serpentine,navigation,waveform}.rs:

- the body: N equal elements, the curvature κ_e = Σ_k C[e, k]·p_k from the routing
  (Table 2.1), the layout and K_b (eq 4.6), exact element means;
- the shape: tangent angles and positions by midpoint antiderivatives with mean zero
  (eq 4.4–4.5 with I₀), and the shape velocity;
- friction: eq 4.7 regularised over δ = 10⁻³ L/T, with the analytic Jacobian;
- time: BDF2 on the COM velocity and angular momentum (backward Euler to start),
  solved by damped Newton;
- the task: eq 4.9–4.14, one period per step.

Only the robot is fixed here (nav2023's numbers), not read from the TOML.
"""

from __future__ import annotations

import math

import numpy as np

TAU = 2 * math.pi

# designs/nav2023.toml
MODULES, PATHS = 6, 4
MODULE_LENGTH, LINK_LENGTH = 0.080, 0.004
K_B = 0.058e-3  # 1/(Pa·m)
AMPLITUDE, PERIOD = 552e3, 1.0
C_PHASE = 1.0  # phase "lead": c = +1
MU_F, MU_B, MU_T = 1.0, 1.0, 1.5
GRAVITY = 9.81
ROUTING = [[3, 2, 1, 4], [2, 1, 4, 3], [1, 4, 3, 2], [4, 3, 2, 1]]
# Chambers 1..4: (side sign, segment): right-proximal, right-distal, left-proximal,
# left-distal (the default layout, docs/design-language.md).
LAYOUT = [(-1.0, 0), (-1.0, 1), (1.0, 0), (1.0, 1)]


def coupling(elements: int) -> np.ndarray:
    """C[e, k]: element curvature per unit pressure on path k (κ = −K_b·Δp)."""
    length = MODULES * MODULE_LENGTH + (MODULES - 1) * LINK_LENGTH
    ds = length / elements
    c = np.zeros((elements, PATHS))
    for m in range(MODULES):
        row = ROUTING[m % len(ROUTING)]
        start = m * (MODULE_LENGTH + LINK_LENGTH)
        for j in range(2):
            a = start + j * MODULE_LENGTH / 2
            b = start + (j + 1) * MODULE_LENGTH / 2
            first = min(int(math.floor(a / ds)), elements - 1)
            last = min(int(math.ceil(b / ds)), elements)
            for e in range(first, last):
                frac = max(min((e + 1) * ds, b) - max(e * ds, a), 0.0) / ds
                if frac == 0.0:
                    continue
                for path in range(PATHS):
                    unit = sum(s for (s, seg), k in zip(LAYOUT, row) if seg == j and k == path + 1)
                    c[e, path] += -K_B * unit * frac
    return c


def base(k: int, t: float, c: float) -> float:
    """Path k's (1-based) unbiased sinusoid, swinging 0..amplitude."""
    u = (t / PERIOD) % 1.0
    return 0.5 * AMPLITUDE * (1.0 + math.sin(c * TAU * u + TAU * (k - 1) / PATHS))


def base_rate(k: int, t: float, c: float) -> float:
    """d/dt of base, exactly (as the native drive computes it)."""
    u = (t / PERIOD) % 1.0
    return 0.5 * AMPLITUDE * math.cos(c * TAU * u + TAU * (k - 1) / PATHS) * c * TAU / PERIOD


def wrap(a: float) -> float:
    w = (a + math.pi) % TAU - math.pi
    return math.pi if w <= -math.pi else w


def solve3(a, b):
    try:
        x = np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        return None
    return x if np.all(np.isfinite(x)) else None


class NumpyNavEnv:
    def __init__(self, elements: int = 125, steps_per_period: int = 100):
        self.n = elements
        self.steps = steps_per_period
        self.length = MODULES * MODULE_LENGTH + (MODULES - 1) * LINK_LENGTH
        self.ds = self.length / elements
        self.C = coupling(elements)
        self.delta = 1e-3 * self.length / PERIOD
        self.max_bias = 0.5 * AMPLITUDE
        self.reset((0.0, 0.5))

    # --- the drive of one period (eq 4.9) ---
    def pressures(self, t):
        c, t0, b_pre, b = self.period
        tr = min(max(t - t0, 0.0), PERIOD)
        p = np.array([base(k + 1, t, c) + b_pre[k] + (b[k] - b_pre[k]) * min(max(tr / PERIOD, 0.0), 1.0) for k in range(4)])
        pd = np.array([base_rate(k + 1, t, c) + (b[k] - b_pre[k]) / PERIOD for k in range(4)])
        return p, pd

    # --- the body (eq 4.4–4.5) ---
    def update_shape(self, t):
        p, pd = self.pressures(t)
        kappa, kdot = self.C @ p, self.C @ pd
        ds = self.ds
        acc = np.concatenate([[0.0], np.cumsum(ds * kappa)[:-1]])
        accd = np.concatenate([[0.0], np.cumsum(ds * kdot)[:-1]])
        th = acc + 0.5 * ds * kappa
        thd = accd + 0.5 * ds * kdot
        th = th - th.mean()
        thd = thd - thd.mean()
        s, c = np.sin(th), np.cos(th)
        gx, gy = -thd * s, thd * c
        px = np.concatenate([[0.0], np.cumsum(0.5 * ds * (c[:-1] + c[1:]))])
        py = np.concatenate([[0.0], np.cumsum(0.5 * ds * (s[:-1] + s[1:]))])
        qx = np.concatenate([[0.0], np.cumsum(0.5 * ds * (gx[:-1] + gx[1:]))])
        qy = np.concatenate([[0.0], np.cumsum(0.5 * ds * (gy[:-1] + gy[1:]))])
        rx, ry, wx, wy = px - px.mean(), py - py.mean(), qx - qx.mean(), qy - qy.mean()
        self.shape = (c, s, rx, ry, wx, wy)
        self.inertia = ds * np.sum(rx * rx + ry * ry)
        self.j_shape = ds * np.sum(rx * wy - ry * wx)

    # --- friction (eq 4.7, μ_f = μ_b) and its Jacobian ---
    def balance(self, z):
        c, s, rx, ry, wx, wy = self.shape
        ds, g, d2 = self.ds, GRAVITY, self.delta**2
        ux = z[0] - z[2] * ry + wx
        uy = z[1] + z[2] * rx + wy
        at = ux * c + uy * s
        an = -ux * s + uy * c
        iq = 1.0 / np.sqrt(at * at + an * an + d2)
        iq3 = iq**3
        ft = -g * MU_F * at * iq
        fn = -g * MU_T * an * iq
        dft_dat = -g * (MU_F * iq - MU_F * at * at * iq3)
        dft_dan = g * MU_F * at * an * iq3
        dfn_dat = g * MU_T * an * at * iq3
        dfn_dan = -g * MU_T * (iq - an * an * iq3)
        fx = ft * c - fn * s
        fy = ft * s + fn * c
        m00 = c * (dft_dat * c - dft_dan * s) - s * (dfn_dat * c - dfn_dan * s)
        m01 = c * (dft_dat * s + dft_dan * c) - s * (dfn_dat * s + dfn_dan * c)
        m10 = s * (dft_dat * c - dft_dan * s) + c * (dfn_dat * c - dfn_dan * s)
        m11 = s * (dft_dat * s + dft_dan * c) + c * (dfn_dat * s + dfn_dan * c)
        dfx_dom = m00 * -ry + m01 * rx
        dfy_dom = m10 * -ry + m11 * rx
        f = ds * np.array([fx.sum(), fy.sum(), (rx * fy - ry * fx).sum()])
        jac = ds * np.array(
            [
                [m00.sum(), m01.sum(), dfx_dom.sum()],
                [m10.sum(), m11.sum(), dfy_dom.sum()],
                [(rx * m10 - ry * m00).sum(), (rx * m11 - ry * m01).sum(), (rx * dfy_dom - ry * dfx_dom).sum()],
            ]
        )
        return f, jac

    def damped_newton(self, z, ev):
        scale = GRAVITY * self.length * max(MU_F, MU_T, MU_B)
        norm = lambda r: math.sqrt(r[0] ** 2 + r[1] ** 2 + (r[2] / self.length) ** 2)
        tiny_v, tiny_w = 1e-9 * self.length / PERIOD, 1e-9 / PERIOD
        r, j = ev(z)
        rn = norm(r)
        for _ in range(60):
            if rn <= 1e-8 * scale:
                return z
            dz = solve3(j, r)
            if dz is None:
                break
            if abs(dz[0]) + abs(dz[1]) <= tiny_v and abs(dz[2]) <= tiny_w:
                return z - dz
            step, accepted = 1.0, False
            for _ in range(30):
                trial = z - step * dz
                rt, jt = ev(trial)
                tn = norm(rt)
                if tn < rn or step < 1e-6:
                    z, r, j, rn = trial, rt, jt, tn
                    accepted = True
                    break
                step *= 0.5
            if not accepted:
                break
        return z

    # --- time stepping ---
    def step_full(self, dt):
        st = self.state
        t1 = st["t"] + dt
        sn0, cs0 = math.sin(st["heading"]), math.cos(st["heading"])
        vb = st["vb"]
        v0 = np.array([cs0 * vb[0] - sn0 * vb[1], sn0 * vb[0] + cs0 * vb[1]])
        prev = self.prev_step if self.prev_step is not None and abs(self.prev_step["dt"] - dt) <= 1e-12 * dt else None
        self.update_shape(t1)
        m, inertia, js = self.length, self.inertia, self.j_shape
        if prev is not None:
            h = dt
            ct = 2 * h / 3

            def ev(w):
                th = (4 * st["heading"] - prev["heading"] + 2 * h * w[2]) / 3
                sn, cs = math.sin(th), math.cos(th)
                vbb = np.array([cs * w[0] + sn * w[1], -sn * w[0] + cs * w[1]])
                f, jb = self.balance(np.array([vbb[0], vbb[1], w[2]]))
                fl = np.array([cs * f[0] - sn * f[1], sn * f[0] + cs * f[1]])
                r = np.empty(3)
                r[:2] = m * (3 * w[:2] - 4 * v0 + prev["v"]) / (2 * h) - fl
                r[2] = (3 * (inertia * w[2] + js) - 4 * st["ang_mom"] + prev["ang_mom"]) / (2 * h) - f[2]
                R = np.array([[cs, -sn], [sn, cs]])
                mv = jb[:2, :2]
                rmrt = R @ mv @ R.T
                jf = np.array([-f[1], f[0]])
                jv = np.array([-vbb[1], vbb[0]])
                dg_dth = R @ (jf - mv @ jv)
                mo = R @ jb[:2, 2]
                tv = jb[2, :2]
                tvr = tv @ R.T
                dt_dth = -(tv @ jv)
                j = np.zeros((3, 3))
                j[:2, :2] = -rmrt + np.eye(2) * (3 * m / (2 * h))
                j[:2, 2] = -(mo + ct * dg_dth)
                j[2, :2] = -tvr
                j[2, 2] = 3 * inertia / (2 * h) - (jb[2, 2] + ct * dt_dth)
                return r, j

            guess = np.array([2 * v0[0] - prev["v"][0], 2 * v0[1] - prev["v"][1], 2 * st["omega"] - prev["omega"]])
            w = self.damped_newton(guess, ev)
            heading = (4 * st["heading"] - prev["heading"] + 2 * dt * w[2]) / 3
            sn, cs = math.sin(heading), math.cos(heading)
            new = dict(
                t=t1,
                x=(4 * st["x"] - prev["x"] + 2 * dt * w[0]) / 3,
                y=(4 * st["y"] - prev["y"] + 2 * dt * w[1]) / 3,
                heading=heading,
                vb=np.array([cs * w[0] + sn * w[1], -sn * w[0] + cs * w[1]]),
                omega=w[2],
                ang_mom=inertia * w[2] + js,
            )
        else:
            cur = np.array([vb[0], vb[1], st["omega"]])
            guess = 2 * cur - self.prev_z if self.prev_z is not None else cur
            self.prev_z = cur
            vb0, j0 = vb.copy(), st["ang_mom"]

            def ev(z):
                f, jb = self.balance(z)
                r = -f
                j = -jb
                r = r + np.array(
                    [m * (z[0] - vb0[0]) / dt - m * z[2] * z[1], m * (z[1] - vb0[1]) / dt + m * z[2] * z[0], (inertia * z[2] + js - j0) / dt]
                )
                j = j + np.array([[m / dt, -m * z[2], -m * z[1]], [m * z[2], m / dt, m * z[0]], [0.0, 0.0, inertia / dt]])
                return r, j

            z = self.damped_newton(guess, ev)
            heading = st["heading"] + dt * z[2]
            s, c = math.sin(heading), math.cos(heading)
            new = dict(
                t=t1,
                x=st["x"] + dt * (c * z[0] - s * z[1]),
                y=st["y"] + dt * (s * z[0] + c * z[1]),
                heading=heading,
                vb=np.array([z[0], z[1]]),
                omega=z[2],
                ang_mom=inertia * z[2] + js,
            )
        self.prev_step = dict(dt=dt, x=st["x"], y=st["y"], heading=st["heading"], v=v0, omega=st["omega"], ang_mom=st["ang_mom"])
        self.state = new

    # --- the task (eq 4.9–4.14) ---
    def reset(self, target):
        self.period = (C_PHASE, 0.0, [0.0] * 4, [0.0] * 4)
        self.prev_z = None
        self.prev_step = None
        self.update_shape(0.0)
        self.state = dict(t=0.0, x=0.0, y=0.0, heading=0.0, vb=np.zeros(2), omega=-self.j_shape / self.inertia, ang_mom=0.0)
        self.target = (float(target[0]), float(target[1]))
        self.hist = [[0.0, 0.0], [0.0, 0.0]]
        self.done = False
        self.dl0 = max(math.hypot(*self.target), 1e-12)
        return self.observe()

    def distance(self):
        return math.hypot(self.target[0] - self.state["x"], self.target[1] - self.state["y"])

    def observe(self):
        dx, dy = self.target[0] - self.state["x"], self.target[1] - self.state["y"]
        dth = wrap(math.atan2(dy, dx) - self.state["heading"])
        return np.array([dx, dy, dth, self.hist[0][0], self.hist[1][0], self.hist[0][1], self.hist[1][1]])

    def step(self, b1, b2, c):
        bm = self.max_bias
        b1, b2 = min(max(b1, -bm), bm), min(max(b2, -bm), bm)
        wave_c = C_PHASE if c >= 0 else -C_PHASE
        b_pre = self.period[3]
        self.period = (wave_c, self.state["t"], b_pre, [max(b1, 0.0), max(b2, 0.0), -min(b1, 0.0), -min(b2, 0.0)])
        self.prev_z = None
        dt = PERIOD / self.steps
        success = False
        if not self.done:
            for _ in range(self.steps):
                self.step_full(dt)
                if self.distance() <= 0.03:
                    success = True
                    break
        self.hist = [[b1, b2], self.hist[0]]
        dl = self.distance()
        s = self.observe()
        d = abs(s[2])
        dr = d if d <= math.pi / 2 else math.pi - d
        reward = -0.15 * dl / self.dl0 - 1.0 * 2 * dr / math.pi + (50.0 if success else 0.0)
        self.done = self.done or success or self.state["t"] >= 150.0 - 1e-9
        return s, reward, self.done, success
