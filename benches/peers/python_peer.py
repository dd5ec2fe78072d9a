#!/usr/bin/env python3
"""Pure-Python peer of forcenav's fig05-disk-pi run: the speed reference of issue 12.

Install: nothing (CPython >= 3.9, standard library only).
Run:     python3 benches/peers/python_peer.py [--runs 3] [--events runs/fig05/events.csv]
                                               [--horizon 100] [--no-stop] [--json]

What it is: the same closed loop as `forcenav run fig05-disk-pi`, written independently in
Python with its 2-D arithmetic in Python floats (no numpy anywhere, nothing compiled):

- the world: a disk and the Π (three capsules folded by the polynomial smooth minimum,
  blend 0.01 m), each obstacle behind its bounding box, a member of the union skipped when a
  squared-distance bound puts it beyond the fold's value + blend (as forcenav's cull);
  unilateral contact K δ n with K = 1e4 N/m, no damping, no friction;
- the plant: 1 kg point mass, command held over the 1 ms control period (zero-order hold),
  10 RK4 substeps of 1e-4 s, the contact force evaluated at every RK4 stage;
- the controller, at 1 kHz on what the robot senses (x, ẋ and the force it exerts, no noise):
  the free law (6) u_s = −K_D ẋ − ∇φ on φ = ‖x − x_D‖²; on a sensed force the reset map and
  the contact law (10) u_s = −K_D ẋ + K_D v_d τ + (K_F Δf + K_I ∫Δf) η; the exit guard (33b)
  with the simplified speed test; re-arm after release; the robust contact recovery
  (re-approach at 5 mm/s along the held η while no force is sensed, give up after 2 s,
  ∫Δf clamped to [−0.5 K_F f_d / K_I, 1 / K_I]); the curvature feed-forward from the
  weighted least-squares rotation rate of the sensed normal over the last 0.1 s (coherence
  ≥ 0.9, soft threshold at two standard errors, |a_c| ≤ 0.1 m/s²); the feedback-linearising
  command u = M u_s + f. These are the Rust defaults that `forcenav show fig05-disk-pi`
  prints (speed_test = "simplified", re_arm = "after_release", contact_recovery = "robust",
  curvature = "measured"); every option the scenario does not select is left out.
- termination: converged when in free mode within 1e-4 m of the goal below 1e-4 m/s, or the
  horizon (100 s).

It asserts that its episodes (hit and exit times, exit causes) match forcenav's to 1 ms —
the times in EXPECTED below, measured with `forcenav run fig05-disk-pi`, or those of an
events.csv given with --events — and exits 1 when they do not. It times only its loop
(world and controller set-up excluded), `--runs` times, and prints the median.
"""
import argparse
import csv
import json
import math
import statistics
import sys
import time

# forcenav run fig05-disk-pi (events.csv): (t_hit, t_exit, exit_cause) per episode, and the
# convergence time of the summary.
EXPECTED = [(1.335, 2.928, "guard"), (10.083, 25.807, "guard")]
EXPECTED_CONVERGED = 57.784
TOL = 1e-3 + 1e-9  # "within 1 ms"; the 1e-9 absorbs the printing of k / 1000

# ---------------------------------------------------------------------------------------
# fig05-disk-pi, as `forcenav show fig05-disk-pi` resolves it
START = (0.6, 0.25)
GOAL = (0.37, 0.6)
MASS = 1.0  # plant and model mass (kg)
STIFFNESS = 1e4  # world.stiffness (N/m)
DISK = (0.535, 0.36, 0.035)  # centre x, y, radius
PI_BLEND = 0.01
PI_CAPSULES = [  # a, b, radius
    ((0.32, 0.55), (0.44, 0.55), 0.01),
    ((0.32, 0.66), (0.44, 0.66), 0.01),
    ((0.44, 0.55), (0.44, 0.66), 0.01),
]
FIELD_SCALE = 1.0
K_D_FREE, K_D_CONTACT, K_F, K_I, F_D = 10.0, 30.0, 0.05, 0.04, 0.1
V_D_RATIO, V_MIN, TIE_TOL, DEFAULT_SLIDE_SIGN = 0.5, 0.001, 1e-9, 1.0
F_ON, DETECT_SAMPLES = 0.0, 1
APPROACH_SPEED, LOST_TIMEOUT, INTEGRAL_LIMIT, WINDUP_FLOOR = 0.005, 2.0, 1.0, 0.5
CURV_WINDOW, CURV_MAX_ACCEL, MIN_COHERENCE, RING = 0.1, 0.1, 0.9, 512
CONTROL_RATE, SUBSTEPS = 1000.0, 10
CONVERGE_TOL, CONVERGE_SPEED = 1e-4, 1e-4

PI, TAU = math.pi, 2.0 * math.pi
sqrt, atan2 = math.sqrt, math.atan2


# --------------------------------------------------------------------------- the world
def capsule_gradient(px, py, a, b, radius):
    """Signed distance to the capsule a–b of `radius` and its (unit) gradient."""
    abx, aby = b[0] - a[0], b[1] - a[1]
    apx, apy = px - a[0], py - a[1]
    l2 = abx * abx + aby * aby
    t = apx * abx + apy * aby
    if l2 == 0.0 or t <= 0.0:
        vx, vy = apx, apy
    elif t >= l2:
        vx, vy = px - b[0], py - b[1]
    else:
        l = sqrt(l2)
        nx, ny = -aby / l, abx / l
        s = nx * apx + ny * apy
        if s < 0.0:
            return -s - radius, -nx, -ny
        return s - radius, nx, ny
    n = sqrt(vx * vx + vy * vy)
    if n > 0.0:
        return n - radius, vx / n, vy / n
    l = sqrt(l2)
    return (-radius, -aby / l, abx / l) if l > 0.0 else (-radius, 1.0, 0.0)


def capsule_surely_beyond(px, py, a, b, radius, bound):
    """True when the capsule's distance at p is certainly above `bound` (no square root)."""
    rr = bound + radius + 1e-9
    if not (rr > 0.0) or not math.isfinite(bound):
        return False
    r2 = rr * rr
    abx, aby = b[0] - a[0], b[1] - a[1]
    apx, apy = px - a[0], py - a[1]
    t = apx * abx + apy * aby
    l2 = abx * abx + aby * aby
    if t <= 0.0 or l2 == 0.0:
        return apx * apx + apy * apy > r2
    if t >= l2:
        qx, qy = px - b[0], py - b[1]
        return qx * qx + qy * qy > r2
    c = abx * apy - aby * apx
    return c * c > r2 * l2


def smooth_union_gradient(px, py, members, k):
    """The polynomial smooth minimum folded left over the capsules, with its gradient."""
    a0, b0, r0 = members[0]
    d, gx, gy = capsule_gradient(px, py, a0, b0, r0)
    for a, b, r in members[1:]:
        negzero = (gx == 0.0 and math.copysign(1.0, gx) < 0.0) or (
            gy == 0.0 and math.copysign(1.0, gy) < 0.0
        )
        if not negzero and capsule_surely_beyond(px, py, a, b, r, d + k):
            continue
        dm, mx, my = capsule_gradient(px, py, a, b, r)
        h = max(k - abs(d - dm), 0.0) / k
        dip = h * h * k * 0.25
        if d <= dm:
            d, w = d - dip, 0.5 * h
        else:
            d, w = dm - dip, 1.0 - 0.5 * h
        gx, gy = gx * (1.0 - w) + mx * w, gy * (1.0 - w) + my * w
    return d, gx, gy


def capsule_aabb(a, b, r):
    return (min(a[0], b[0]) - r, min(a[1], b[1]) - r, max(a[0], b[0]) + r, max(a[1], b[1]) + r)


def make_world():
    cx, cy, r = DISK
    disk_box = (cx - r, cy - r, cx + r, cy + r)
    boxes = [capsule_aabb(*m) for m in PI_CAPSULES]
    grow = min(len(PI_CAPSULES) - 1, 4) * 0.25 * PI_BLEND
    pi_box = (
        min(bx[0] for bx in boxes) - grow,
        min(bx[1] for bx in boxes) - grow,
        max(bx[2] for bx in boxes) + grow,
        max(bx[3] for bx in boxes) + grow,
    )
    return disk_box, pi_box


DISK_BOX, PI_BOX = make_world()


def contact(px, py):
    """Force the obstacles exert on the point robot at p, and the deepest penetration."""
    fx = fy = pen = 0.0
    lo_x, lo_y, hi_x, hi_y = DISK_BOX
    if not (px < lo_x or py < lo_y or px > hi_x or py > hi_y):
        cx, cy, r = DISK
        vx, vy = px - cx, py - cy
        n = sqrt(vx * vx + vy * vy)
        delta = 0.0 - (n - r)
        if delta > 0.0:
            # the unit gradient, normalised once more as forcenav's projection does
            if n > 0.0:
                gx, gy = vx / n, vy / n
                g = sqrt(gx * gx + gy * gy)
                nx, ny = gx / g, gy / g
            else:
                nx, ny = 1.0, 0.0
            fn = STIFFNESS * delta
            fx += fn * nx
            fy += fn * ny
            pen = delta
    lo_x, lo_y, hi_x, hi_y = PI_BOX
    if not (px < lo_x or py < lo_y or px > hi_x or py > hi_y):
        d, gx, gy = smooth_union_gradient(px, py, PI_CAPSULES, PI_BLEND)
        delta = 0.0 - d
        if delta > 0.0:
            g = sqrt(gx * gx + gy * gy)
            if g > 0.0 and math.isfinite(g):
                nx, ny = gx / g, gy / g
            else:
                nx, ny = 1.0, 0.0
            fn = STIFFNESS * delta
            fx += fn * nx
            fy += fn * ny
            if delta > pen:
                pen = delta
    return fx, fy, pen


def integrate(ux, uy, x, y, vx, vy, dt, n):
    """M ẍ = u + F(x) over dt with u held, by n RK4 substeps."""
    h = dt / n
    hh = 0.5 * h
    m = MASS
    for _ in range(n):
        fx, fy, _p = contact(x, y)
        a1x, a1y = (ux + fx) / m, (uy + fy) / m
        x2, y2, v2x, v2y = x + hh * vx, y + hh * vy, vx + hh * a1x, vy + hh * a1y
        fx, fy, _p = contact(x2, y2)
        a2x, a2y = (ux + fx) / m, (uy + fy) / m
        x3, y3, v3x, v3y = x + hh * v2x, y + hh * v2y, vx + hh * a2x, vy + hh * a2y
        fx, fy, _p = contact(x3, y3)
        a3x, a3y = (ux + fx) / m, (uy + fy) / m
        x4, y4, v4x, v4y = x + h * v3x, y + h * v3y, vx + h * a3x, vy + h * a3y
        fx, fy, _p = contact(x4, y4)
        a4x, a4y = (ux + fx) / m, (uy + fy) / m
        h6 = h / 6.0
        x += h6 * (vx + 2.0 * v2x + 2.0 * v3x + v4x)
        y += h6 * (vy + 2.0 * v2y + 2.0 * v3y + v4y)
        vx += h6 * (a1x + 2.0 * a2x + 2.0 * a3x + a4x)
        vy += h6 * (a1y + 2.0 * a2y + 2.0 * a3y + a4y)
    return x, y, vx, vy


# --------------------------------------------------------------------------- the controller
class NormalRate:
    """Ring buffer of the sensed normal's angle (unwrapped), weight ‖f‖² and direction."""

    def __init__(self):
        self.t = [0.0] * RING
        self.angle = [0.0] * RING
        self.weight = [0.0] * RING
        self.dx = [0.0] * RING
        self.dy = [0.0] * RING
        self.head = 0
        self.len = 0

    def clear(self):
        self.head = 0
        self.len = 0

    def push(self, t, fx, fy):
        raw = atan2(fy, fx)
        if self.len == 0:
            a = raw
        else:
            prev = self.angle[(self.head - 1) % RING]
            a = prev + (raw - prev + PI) % TAU - PI
        i = self.head
        self.t[i] = t
        self.angle[i] = a
        n2 = fx * fx + fy * fy
        n = sqrt(n2)
        self.weight[i] = n2
        self.dx[i] = fx / n
        self.dy[i] = fy / n
        self.head = (i + 1) % RING
        self.len = min(self.len + 1, RING)

    def rate(self, now, window, min_samples):
        """Weighted least-squares slope of the angle over the last `window` s:
        (omega, std_err, coherence), or None."""
        n = 0
        sw = st = sa = rx = ry = 0.0
        idx = []
        for k in range(self.len):
            i = (self.head - 1 - k) % RING
            ti = self.t[i]
            if ti <= now - window:
                break
            w = self.weight[i]
            sw += w
            rx += w * self.dx[i]
            ry += w * self.dy[i]
            st += w * (ti - now)
            sa += w * self.angle[i]
            idx.append(i)
            n += 1
        if n < max(min_samples, 3) or sw <= 0.0:
            return None
        tm, am = st / sw, sa / sw
        stt = sta = saa = 0.0
        for i in idx:
            w = self.weight[i]
            dt, da = self.t[i] - now - tm, self.angle[i] - am
            stt += w * dt * dt
            sta += w * dt * da
            saa += w * da * da
        if stt <= 0.0:
            return None
        omega = sta / stt
        residual = max(saa - omega * sta, 0.0)
        return omega, sqrt(residual / ((n - 2) * stt)), sqrt(rx * rx + ry * ry) / sw


class Supervisor:
    """The hybrid automaton: free law (6), contact law (10), guards (33a)/(33b)."""

    def __init__(self, period):
        self.period = period
        self.contact = False
        self.armed = True
        self.f_exit = 0.0
        self.above = 0
        self.eta = (math.nan, math.nan)
        self.integral = 0.0
        self.ep = None  # [t_hit, phi_hit, slide_sign, v_d, speed_ref, lost_time]
        self.rate = NormalRate()
        window = min(CURV_WINDOW, RING * period)
        self.window = window
        self.min_samples = max(int(round(0.5 * window / period)), 2)

    def step(self, t, x, y, vx, vy, fx, fy):
        """One sample: returns (u_s, transition) with transition None, "hit" or an exit cause."""
        rx, ry = x - GOAL[0], y - GOAL[1]
        phi = FIELD_SCALE * (rx * rx + ry * ry)
        gx, gy = FIELD_SCALE * (2.0 * rx), FIELD_SCALE * (2.0 * ry)
        fnorm = sqrt(fx * fx + fy * fy)
        sensing = fnorm - F_ON > 0.0
        if sensing and fnorm > 0.0:
            self.eta = (fx / fnorm, fy / fnorm)
        ex, ey = self.eta
        speed = sqrt(vx * vx + vy * vy)
        transition = None
        if not self.contact:
            if not self.armed:
                self.armed = (not sensing) or fnorm > 2.0 * max(self.f_exit, F_D) + F_ON
            self.above = self.above + 1 if (self.armed and sensing) else 0
            if self.above >= max(DETECT_SAMPLES, 1):
                self.above = 0
                downhill = -(gx * -ey + gy * ex)  # −∇φ · R(90°)η
                if abs(downhill) <= TIE_TOL * sqrt(gx * gx + gy * gy):
                    sign = DEFAULT_SLIDE_SIGN
                else:
                    sign = math.copysign(1.0, downhill)
                v_d = max(V_D_RATIO * speed, V_MIN)
                self.ep = [t, phi, sign, v_d, max(speed, V_MIN / V_D_RATIO), 0.0]
                self.integral = 0.0
                self.rate.clear()
                self.contact = True
                transition = "hit"
        else:
            ep = self.ep
            ep[5] = 0.0 if sensing else ep[5] + self.period
            g_phi = phi - ep[1]
            g_dir = -(gx * ex + gy * ey)
            g_speed = speed - ep[4]
            cause = None
            if g_phi < 0.0 and g_dir < 0.0 and g_speed < 0.0:
                cause = "guard"
            elif ep[5] >= LOST_TIMEOUT - 1e-12:
                cause = "contact_lost"
            if cause is not None:
                self.contact = False
                self.ep = None
                self.integral = 0.0
                self.f_exit = fnorm
                self.armed = cause == "contact_lost"
                transition = cause

        if self.contact:
            sign, v_d = self.ep[2], self.ep[3]
            tx, ty = sign * -ey, sign * ex
            delta_f = F_D - fnorm
            approach = 0.0 if sensing else APPROACH_SPEED
            k = K_D_CONTACT
            s = K_F * delta_f + K_I * self.integral + k * approach
            kv = k * v_d
            usx = -k * vx + kv * tx + s * ex
            usy = -k * vy + kv * ty + s * ey
            # curvature feed-forward (paper-notes §2.11e)
            if sensing and fnorm > 0.0:
                self.rate.push(t, fx, fy)
                e = self.rate.rate(t, self.window, self.min_samples)
                if e is not None and e[2] >= MIN_COHERENCE:
                    omega, se = e[0], e[1]
                    w = math.copysign(1.0, omega) * max(abs(omega) - 2.0 * se, 0.0)
                    a = -w * (vx * -ey + vy * ex)
                    a = min(max(a, -CURV_MAX_ACCEL), CURV_MAX_ACCEL)
                    usx += a * ex
                    usy += a * ey
            if sensing:
                self.integral += delta_f * self.period
            lo = -WINDUP_FLOOR * K_F * F_D / K_I
            hi = INTEGRAL_LIMIT / K_I
            self.integral = min(max(self.integral, lo), hi)
            return usx, usy, transition
        return -K_D_FREE * vx - gx, -K_D_FREE * vy - gy, transition


# --------------------------------------------------------------------------- the run
def run(horizon, stop_at_convergence, on_row=None):
    """The closed loop from START; returns (episodes, t_converged, steps, loop seconds).
    `on_row(k, x, y, vx, vy, ux, uy)` is called at every sample when given."""
    period = 1.0 / CONTROL_RATE
    steps = int(math.ceil(horizon * CONTROL_RATE))
    sup = Supervisor(period)
    x, y = START
    vx = vy = 0.0
    episodes = []  # [t_hit, t_exit or None, cause or None]
    t_converged = None
    k = 0
    t0 = time.perf_counter()
    while True:
        t = k / CONTROL_RATE
        # sense: the force the robot exerts on the obstacle (noise-free sensor)
        cfx, cfy, _pen = contact(x, y)
        fmx, fmy = -cfx, -cfy
        # control: u = M u_s + f
        usx, usy, tr = sup.step(t, x, y, vx, vy, fmx, fmy)
        ux, uy = MASS * usx + fmx, MASS * usy + fmy
        if on_row is not None:
            on_row(k, x, y, vx, vy, ux, uy)
        if tr == "hit":
            episodes.append([t, None, None])
        elif tr is not None:
            episodes[-1][1], episodes[-1][2] = t, tr
        # terminate
        if not sup.contact and t_converged is None:
            dx, dy = x - GOAL[0], y - GOAL[1]
            if sqrt(dx * dx + dy * dy) < CONVERGE_TOL and sqrt(vx * vx + vy * vy) < CONVERGE_SPEED:
                t_converged = t
                if stop_at_convergence:
                    break
        if k >= steps:
            break
        # integrate
        x, y, vx, vy = integrate(ux, uy, x, y, vx, vy, period, SUBSTEPS)
        k += 1
    return episodes, t_converged, k, time.perf_counter() - t0


def read_events(path):
    with open(path, newline="") as f:
        return [
            (float(r["t_hit"]), float(r["t_exit"]) if r["t_exit"] else None, r["exit_cause"])
            for r in csv.DictReader(f)
        ]


def compare_trajectory(path, horizon, stop_at_convergence):
    """Rows of forcenav's trajectory.csv at `path` whose x, y, vx, vy, ux, uy differ in any bit
    from the peer's: (rows compared, rows different, first difference)."""
    cols = ("x", "y", "vx", "vy", "ux", "uy")
    with open(path, newline="") as f:
        want = {round(float(r["t"]) * CONTROL_RATE): tuple(float(r[c]) for c in cols)
                for r in csv.DictReader(f)}
    seen = [0, 0, None]

    def on_row(k, *got):
        w = want.get(k)
        if w is not None:
            seen[0] += 1
            if w != got:
                seen[1] += 1
                if seen[2] is None:
                    seen[2] = (k, dict(zip(cols, w)), dict(zip(cols, got)))

    run(horizon, stop_at_convergence, on_row)
    return seen[0], seen[1], seen[2], len(want)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="timed runs (median reported)")
    ap.add_argument("--events", help="forcenav's events.csv to compare with (default: EXPECTED)")
    ap.add_argument("--horizon", type=float, default=100.0, help="sim.horizon (s)")
    ap.add_argument("--no-stop", action="store_true",
                    help="run the whole horizon (sim.stop_at_convergence = false)")
    ap.add_argument("--json", action="store_true", help="print one JSON line instead of text")
    ap.add_argument("--trajectory",
                    help="forcenav's trajectory.csv of the same run: compare x, y, vx, vy, ux, uy "
                         "bit for bit at its rows (untimed), exit 1 on any difference")
    a = ap.parse_args()
    if a.trajectory:
        n, bad, first, rows = compare_trajectory(a.trajectory, a.horizon, not a.no_stop)
        print(f"trajectory: {n} of {rows} rows compared, {bad} differ in some bit"
              + (f"; first at k = {first[0]}: forcenav {first[1]}, peer {first[2]}" if first else ""))
        if bad or n != rows:
            sys.exit(1)
        return
    expected = read_events(a.events) if a.events else EXPECTED
    times, result = [], None
    for _ in range(max(a.runs, 1)):
        eps, t_conv, steps, secs = run(a.horizon, not a.no_stop)
        times.append(secs)
        result = (eps, t_conv, steps)
    eps, t_conv, steps = result
    ok = len(eps) == len(expected)
    for (h, e, c), (h0, e0, c0) in zip(eps, expected):
        ok &= abs(h - h0) <= TOL and c == c0
        ok &= (e is None and e0 is None) or (e is not None and e0 is not None and abs(e - e0) <= TOL)
    if not a.events and not a.no_stop and a.horizon >= 100.0:
        ok &= t_conv is not None and abs(t_conv - EXPECTED_CONVERGED) <= TOL
    med = statistics.median(times)
    if a.json:
        print(json.dumps({"median_s": med, "times_s": times, "steps": steps,
                          "episodes": eps, "t_converged": t_conv, "match": ok}))
    else:
        for i, (h, e, c) in enumerate(eps, 1):
            print(f"episode {i}: hit {h:.3f} s, exit {e if e is None else format(e, '.3f')} s, {c}")
        print(f"converged at {t_conv} s, {steps} control steps")
        print("loop times (s): " + ", ".join(f"{s:.3f}" for s in times) + f"; median {med:.3f} s")
    if not ok:
        print(f"FAIL: episodes {eps} differ from forcenav's {expected} by more than 1 ms",
              file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
