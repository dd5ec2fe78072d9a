"""Controller and ArmController: the same commands as forcenav's own loop (in the plane and in
space), hand-written plants, the clock and the input checks."""

import pathlib

import numpy as np
import pytest

import forcenav

FIG05_3D = str(pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "space" / "fig05-3d.toml")


def bits_equal(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return bool(((a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))).all())


def test_controller_replays_forcenavs_loop_bit_for_bit():
    # Fed the samples forcenav's run loop fed its controller (row k: x, v and the measured
    # force at t_k), Controller returns the same command u, mode, episode and guard values.
    run = forcenav.run("fig05-disk-pi")
    tr = run.trajectory
    c = forcenav.Controller("fig05-disk-pi")
    assert c.period == 1e-3
    n = len(run)
    u = np.empty((n, 2))
    mode = np.empty(n, dtype=np.int8)
    episode = np.empty(n)
    g = {k: np.empty(n) for k in ("g_force", "g_phi", "g_dir", "g_speed")}
    X = np.column_stack([tr["x"], tr["y"]])
    V = np.column_stack([tr["vx"], tr["vy"]])
    F = np.column_stack([tr["fx"], tr["fy"]])
    for k in range(n):
        u[k] = c.step(tr["t"][k], X[k], V[k], F[k])
        mode[k] = forcenav.MODE_NAMES.index(c.mode)
        episode[k] = c.episode
        for name, value in c.guards.items():
            g[name][k] = value
    assert bits_equal(u[:, 0], tr["ux"]) and bits_equal(u[:, 1], tr["uy"])
    assert (mode == tr["mode"]).all()
    assert bits_equal(episode, tr["episode"])
    for name in g:
        assert bits_equal(g[name], tr[name]), name
    assert c.episode == 2 and c.mode == "free"


def test_3d_controller_replays_forcenavs_loop_bit_for_bit():
    # fig05-3d: the samples of forcenav's run in space (3-vectors) give back its commands
    # u = (ux, uy, uz), modes, episodes and guard values, bit for bit.
    run = forcenav.run(FIG05_3D)
    assert run.summary["termination"] == "converged"
    tr = run.trajectory
    c = forcenav.Controller(FIG05_3D)
    assert c.dim == 3 and c.period == 1e-3
    np.testing.assert_array_equal(c.start, [0.6, 0.25, 0.05])
    np.testing.assert_array_equal(c.goal, [0.37, 0.6, 0.0])
    n = len(run)
    u = np.empty((n, 3))
    mode = np.empty(n, dtype=np.int8)
    episode = np.empty(n)
    g = {k: np.empty(n) for k in ("g_force", "g_phi", "g_dir", "g_speed")}
    eta = np.empty((n, 3))
    X = np.column_stack([tr["x"], tr["y"], tr["z"]])
    V = np.column_stack([tr["vx"], tr["vy"], tr["vz"]])
    F = np.column_stack([tr["fx"], tr["fy"], tr["fz"]])
    for k in range(n):
        u[k] = c.step(tr["t"][k], X[k], V[k], F[k])
        mode[k] = forcenav.MODE_NAMES.index(c.mode)
        episode[k] = c.episode
        for name, value in c.guards.items():
            g[name][k] = value
        eta[k] = c.info["eta"]
    for j, axis in enumerate("xyz"):
        assert bits_equal(u[:, j], tr[f"u{axis}"]), axis
        assert bits_equal(eta[:, j], tr[f"eta_{axis}"]), axis
    assert (mode == tr["mode"]).all()
    assert bits_equal(episode, tr["episode"])
    for name in g:
        assert bits_equal(g[name], tr[name]), name
    assert c.episode == 2 and c.mode == "free"
    assert c.info["grad"].shape == c.info["u_s"].shape == c.info["tau"].shape == (3,)


def test_arm_controller_replays_forcenavs_loop_bit_for_bit():
    run = forcenav.run("fig12-arm-disk-pi", set={"sim.horizon": 15.0})
    tr = run.trajectory
    c = forcenav.ArmController("fig12-arm-disk-pi")
    assert c.n == 3
    np.testing.assert_array_equal(c.q0, [tr["q1"][0], tr["q2"][0], tr["q3"][0]])
    Q = np.column_stack([tr["q1"], tr["q2"], tr["q3"]])
    QD = np.column_stack([tr["qd1"], tr["qd2"], tr["qd3"]])
    F = np.column_stack([tr["fx"], tr["fy"]])
    tau = np.empty_like(Q)
    mode = np.empty(len(run), dtype=np.int8)
    for k in range(len(run)):
        tau[k] = c.step(tr["t"][k], Q[k], QD[k], F[k])
        mode[k] = forcenav.MODE_NAMES.index(c.mode)
    for j in range(3):
        assert bits_equal(tau[:, j], tr[f"tau{j + 1}"]), j
    assert (mode == tr["mode"]).all()
    assert c.episode == int(tr["episode"][-1]) >= 1
    np.testing.assert_array_equal(c.tip_position(Q[-1]), [tr["x"][-1], tr["y"][-1]])
    assert c.touched_points == run.summary["touched_points"]


def disk_plant_step(x, v, u, dt, n, center, radius, k, mass=1.0):
    """A hand-written plant: a point mass pushed by a frictionless spring disk (force K δ
    along the outward normal, δ the penetration), u held, RK4 with n substeps."""

    def accel(x, v):
        d = x - center
        r = np.hypot(*d)
        pen = radius - r
        f = k * pen * d / r if pen > 0 else np.zeros(2)
        return (u + f) / mass

    h = dt / n
    for _ in range(n):
        a1 = accel(x, v)
        x2, v2 = x + 0.5 * h * v, v + 0.5 * h * a1
        a2 = accel(x2, v2)
        x3, v3 = x + 0.5 * h * v2, v + 0.5 * h * a2
        a3 = accel(x3, v3)
        x4, v4 = x + h * v3, v + h * a3
        a4 = accel(x4, v4)
        x = x + h / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    return x, v


def contact_force_exerted(x, center, radius, k):
    d = x - center
    r = np.hypot(*d)
    pen = radius - r
    return -k * pen * d / r if pen > 0 else np.zeros(2)


def test_controller_drives_a_hand_written_numpy_plant_round_the_disk():
    # fig05's controller on a numpy point mass against fig05's disk only (no Π): it touches
    # the disk, regulates the force to f_d while sliding, and leaves by the guard G_c (33b),
    # at the times forcenav's own simulation of fig05 gives for the same disk episode (the
    # plant is the same model: the same spring, RK4 with 10 substeps, u held).
    ref = forcenav.run("fig05-disk-pi").events[0]
    c = forcenav.Controller("fig05-disk-pi")
    center, radius, k = np.array([0.535, 0.36]), 0.035, 1e4
    f_d = c.config["f_d"]
    x, v = c.start.copy(), np.zeros(2)
    hit = exit_ = None
    forces = []
    for step in range(4000):
        t = step / 1000.0
        f = contact_force_exerted(x, center, radius, k)
        u = c.step(t, x, v, f)
        tr = c.info["transition"]
        if tr == "hit":
            hit = t
        elif tr is not None:
            exit_ = (t, tr)
            break
        if c.mode == "contact" and hit is not None and t > hit + 0.5:
            forces.append(np.hypot(*f))
        x, v = disk_plant_step(x, v, u, 1e-3, 10, center, radius, k)
    assert hit is not None and exit_ is not None, (hit, exit_)
    assert exit_[1] == "guard"
    assert c.episode == 1 and c.mode == "free"
    assert abs(hit - ref["t_hit"]) <= 2e-3, (hit, ref["t_hit"])
    assert abs(exit_[0] - ref["t_exit"]) <= 0.01 * ref["t_exit"], (exit_[0], ref["t_exit"])
    # Force regulated once the impact transient (~0.3 s, scenario notes) has settled: the
    # disk episode's median error in forcenav's run is 0.035 N (the slide round a 3.5 cm disk).
    assert np.median(np.abs(np.array(forces) - f_d)) < 0.05


def sphere_plant_step(x, v, u, dt, n, center, radius, k, mass=1.0):
    """disk_plant_step in space: a point mass pushed by a frictionless spring ball."""

    def accel(x, v):
        d = x - center
        r = np.linalg.norm(d)
        pen = radius - r
        f = k * pen * d / r if pen > 0 else np.zeros(3)
        return (u + f) / mass

    h = dt / n
    for _ in range(n):
        a1 = accel(x, v)
        x2, v2 = x + 0.5 * h * v, v + 0.5 * h * a1
        a2 = accel(x2, v2)
        x3, v3 = x + 0.5 * h * v2, v + 0.5 * h * a2
        a3 = accel(x3, v3)
        x4, v4 = x + h * v3, v + h * a3
        a4 = accel(x4, v4)
        x = x + h / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    return x, v


def test_3d_controller_drives_a_hand_written_numpy_plant_round_the_sphere():
    # fig05-3d's controller on a numpy point mass in space against the scenario's sphere only:
    # it touches the sphere, regulates the force while sliding round it, and leaves by the
    # guard at the times of forcenav's own sphere episode (the same spring model, RK4 with 10
    # substeps, u held), with the same tolerances as the planar test.
    ref = forcenav.run(FIG05_3D).events[0]
    c = forcenav.Controller(FIG05_3D)
    center, radius, k = np.array([0.535, 0.36, 0.03]), 0.035, 1e4
    f_d = c.config["f_d"]
    x, v = c.start.copy(), np.zeros(3)
    hit = exit_ = None
    forces, zs = [], []
    for step in range(6000):
        t = step / 1000.0
        d = x - center
        pen = radius - np.linalg.norm(d)
        f = -k * pen * d / np.linalg.norm(d) if pen > 0 else np.zeros(3)
        u = c.step(t, x, v, f)
        assert u.shape == (3,)
        tr = c.info["transition"]
        if tr == "hit":
            hit = t
        elif tr is not None:
            exit_ = (t, tr)
            break
        if c.mode == "contact" and hit is not None and t > hit + 0.5:
            forces.append(np.linalg.norm(f))
        zs.append(x[2])
        x, v = sphere_plant_step(x, v, u, 1e-3, 10, center, radius, k)
    assert hit is not None and exit_ is not None, (hit, exit_)
    assert exit_[1] == "guard"
    assert c.episode == 1 and c.mode == "free"
    assert abs(hit - ref["t_hit"]) <= 2e-3, (hit, ref["t_hit"])
    assert abs(exit_[0] - ref["t_exit"]) <= 0.01 * ref["t_exit"], (exit_[0], ref["t_exit"])
    np.testing.assert_allclose(x, [ref["x_exit"], ref["y_exit"], ref["z_exit"]], atol=1e-3)
    assert np.median(np.abs(np.array(forces) - f_d)) < 0.05
    assert max(zs) - min(zs) > 0.005  # not a planar slide


def test_vectors_of_the_wrong_length_raise_vector_error_naming_the_argument():
    c3 = forcenav.Controller(FIG05_3D)
    c2 = forcenav.Controller("fig05-disk-pi")
    z2, z3 = np.zeros(2), np.zeros(3)
    for c, good, bad in ((c3, z3, z2), (c2, z2, z3)):
        for i, name in enumerate(("x", "v", "f")):
            args = [good, good, good]
            args[i] = bad
            with pytest.raises(forcenav.VectorError, match=f"^{name} must have {good.size} entries") as e:
                c.step(0.0, *args)
            assert isinstance(e.value, ValueError)
            assert (e.value.argument, e.value.expected, e.value.shape) == (name, good.size, (bad.size,))
        with pytest.raises(forcenav.VectorError) as e:
            c.step(0.0, good, good, np.zeros((good.size, 1)))
        assert (e.value.argument, e.value.shape) == ("f", (good.size, 1))
        with pytest.raises(forcenav.VectorError) as e:
            c.step(0.0, good, [0.0] * (good.size - 1) + [np.nan], good)
        assert e.value.argument == "v" and "not finite" in str(e.value)
        with pytest.raises(forcenav.VectorError) as e:
            c.step(0.0, ["a"] * good.size, good, good)
        assert e.value.argument == "x" and e.value.shape is None
        assert c.info is None  # a refused step changes nothing
    a = forcenav.ArmController("fig12-arm-disk-pi")
    with pytest.raises(forcenav.VectorError) as e:
        a.step(0.0, a.q0, np.zeros(3), z3)
    assert (e.value.argument, e.value.expected) == ("f_tip", 2)
    with pytest.raises(forcenav.VectorError) as e:
        a.step(0.0, [0.0, 0.0], np.zeros(3), z2)
    assert (e.value.argument, e.value.expected) == ("q", 3)


def test_the_clock_must_advance_by_one_period():
    c = forcenav.Controller("fig05-disk-pi")
    z = np.zeros(2)
    c.step(5.0, c.start, z, z)  # the first step may be at any t
    c.step(5.001 + 0.9e-9, c.start, z, z)
    for bad in (5.001 + 0.9e-9, 5.0025, 5.003 + 1e-6, 4.0):
        with pytest.raises(ValueError, match="control period"):
            c.step(bad, c.start, z, z)
    c.step(5.002, c.start, z, z)  # a rejected call changes nothing
    c.reset()
    c.step(0.0, c.start, z, z)
    assert c.episode == 0 and c.mode == "free"


def test_bad_shapes_and_non_finite_values_raise_value_error():
    c = forcenav.Controller("fig05-disk-pi")
    z = np.zeros(2)
    for args in (([0.6], z, z), (z, np.zeros(3), z), (z, z, np.zeros((2, 1))),
                 ([0.6, np.nan], z, z), (z, [np.inf, 0.0], z), (z, z, ["a", "b"])):
        with pytest.raises(ValueError):
            c.step(0.0, *args)
    with pytest.raises(ValueError):
        c.step(float("nan"), z, z, z)
    a = forcenav.ArmController("fig12-arm-disk-pi")
    with pytest.raises(ValueError):
        a.step(0.0, [0.0, 0.0], [0.0, 0.0], z)
    with pytest.raises(ValueError):
        a.step(0.0, a.q0, [0.0, np.nan, 0.0], z)
    tau = a.step(0.0, a.q0, np.zeros(3), z)
    assert tau.shape == (3,) and np.isfinite(tau).all()


def test_the_controller_matches_its_robot_kind():
    with pytest.raises(ValueError, match="ArmController"):
        forcenav.Controller("fig12-arm-disk-pi")
    with pytest.raises(ValueError, match="forcenav.Controller"):
        forcenav.ArmController("fig05-disk-pi")


def test_guards_are_named_and_nan_in_free_mode():
    c = forcenav.Controller("fig05-disk-pi")
    assert c.guards == {} and c.info is None
    c.step(0.0, c.start, np.zeros(2), np.zeros(2))
    g = c.guards
    assert list(g) == ["g_force", "g_phi", "g_dir", "g_speed"]
    assert g["g_force"] == -c.config["f_on"]
    assert all(np.isnan(g[k]) for k in ("g_phi", "g_dir", "g_speed"))
