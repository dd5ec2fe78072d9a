"""`forcenav export mjcf` (the built CLI) against the hand-written MuJoCo model: fig05 exported
and loaded by MuJoCo has the bodies, joints, actuators, geoms (types, placements, sizes,
compliance), timestep and integrator of examples/mujoco/fig05_point_mass.xml, and
examples/mujoco/mujoco_fig05.py's closed loop on it gives the same episodes as on the
hand-written file; fig05-3d exported and loaded by MuJoCo is a body on three slides among a
sphere and three boxes, and a box turned by an rpy is turned as forcenav turns it (URDF's
R = Rz(yaw)·Ry(pitch)·Rx(roll))."""

import importlib.util
import pathlib
import subprocess

import mujoco
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "mujoco"
HAND_WRITTEN = EXAMPLES / "fig05_point_mass.xml"
FIG05_3D = ROOT / "scenarios" / "space" / "fig05-3d.toml"


def export(forcenav_bin, scenario, out, *args) -> mujoco.MjModel:
    p = subprocess.run([str(forcenav_bin), "export", "mjcf", str(scenario), "--out", str(out), *args],
                       capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    return mujoco.MjModel.from_xml_path(str(out))


@pytest.fixture(scope="module")
def exported(forcenav_bin, tmp_path_factory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("export") / "fig05.xml"
    p = subprocess.run([str(forcenav_bin), "export", "mjcf", "fig05-disk-pi", "--out", str(out)],
                       capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    assert "4 geoms for 2 obstacles" in p.stdout
    return out


def geoms(m: mujoco.MjModel):
    """Each geom's type, body, placement, size and contact parameters, in order."""
    return [dict(type=int(m.geom_type[i]), body=int(m.geom_bodyid[i]),
                 pos=m.geom_pos[i].copy(), quat=m.geom_quat[i].copy(), size=m.geom_size[i].copy(),
                 solref=m.geom_solref[i].copy(), solimp=m.geom_solimp[i].copy(),
                 condim=int(m.geom_condim[i]), friction=m.geom_friction[i].copy(),
                 contype=int(m.geom_contype[i]), conaffinity=int(m.geom_conaffinity[i]))
            for i in range(m.ngeom)]


def test_exported_fig05_is_the_hand_written_model(exported):
    a = mujoco.MjModel.from_xml_path(str(exported))
    b = mujoco.MjModel.from_xml_path(str(HAND_WRITTEN))
    assert a.opt.timestep == b.opt.timestep == 1e-4
    assert a.opt.integrator == b.opt.integrator
    np.testing.assert_array_equal(a.opt.gravity, b.opt.gravity)
    # Bodies: the world and the robot, of the same mass and inertia.
    assert a.nbody == b.nbody == 2
    np.testing.assert_allclose(a.body_mass, b.body_mass)
    np.testing.assert_allclose(a.body_inertia, b.body_inertia)
    # Joints: two slides along x and y; motors on them with gear 1.
    assert a.njnt == b.njnt == 2
    np.testing.assert_array_equal(a.jnt_type, b.jnt_type)
    np.testing.assert_allclose(a.jnt_axis, b.jnt_axis)
    assert a.nu == b.nu == 2
    np.testing.assert_array_equal(a.actuator_trnid, b.actuator_trnid)
    np.testing.assert_allclose(a.actuator_gear, b.actuator_gear)
    # Geoms: the disk, the Π's three capsules and the robot sphere, one for one.
    ga, gb = geoms(a), geoms(b)
    assert len(ga) == len(gb) == 5
    for i, (x, y) in enumerate(zip(ga, gb)):
        for k in x:
            if k == "quat":  # q and −q are one rotation
                assert np.allclose(x[k], y[k], atol=1e-12) or np.allclose(x[k], -y[k], atol=1e-12), (i, k)
            else:
                np.testing.assert_allclose(x[k], y[k], atol=1e-12, err_msg=f"geom {i} {k}")
    robot = mujoco.mj_name2id(a, mujoco.mjtObj.mjOBJ_GEOM, "robot")
    assert robot == 4 and a.geom_bodyid[robot] == 1
    # The start as a keyframe; the goal as a site that does not collide.
    assert a.nkey == 1
    np.testing.assert_allclose(a.key_qpos[0], [0.6, 0.25])
    assert a.nsite == 1


def load_example():
    spec = importlib.util.spec_from_file_location("mujoco_fig05", EXAMPLES / "mujoco_fig05.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_example_loop_on_the_exported_model_gives_the_same_episodes(exported, monkeypatch):
    ex = load_example()
    runs = {}
    for name, path in (("hand-written", HAND_WRITTEN), ("exported", exported)):
        monkeypatch.setattr(ex, "MJCF", str(path))
        rec, episodes, t_conv = ex.run_mujoco()
        runs[name] = (episodes, t_conv, float(rec["f"].max()))
    (ea, ta, fa), (eb, tb, fb) = runs["hand-written"], runs["exported"]
    assert [e["obstacle"] for e in ea] == [e["obstacle"] for e in eb] == ["disk", "Π"]
    # The same model steps the same: every event at the same control sample.
    for a, b in zip(ea, eb):
        assert a["t_hit"] == b["t_hit"] and a["t_exit"] == b["t_exit"]
        assert a["exit_cause"] == b["exit_cause"] == "guard"
    assert ta is not None and ta == tb
    assert abs(fa - fb) <= 1e-9 * fa


def test_exported_fig05_3d_is_a_body_on_three_slides(forcenav_bin, tmp_path):
    m = export(forcenav_bin, FIG05_3D, tmp_path / "fig05-3d.xml")
    assert m.opt.timestep == 1e-4
    np.testing.assert_array_equal(m.opt.gravity, [0, 0, 0])
    assert m.nbody == 2 and m.body_mass[1] == 1.0
    assert m.njnt == 3 and m.nq == 3 and m.nu == 3
    assert (m.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE).all()
    np.testing.assert_array_equal(m.jnt_axis, np.eye(3))
    np.testing.assert_array_equal(m.actuator_trnid[:, 0], [0, 1, 2])
    g = geoms(m)
    assert [x["type"] for x in g] == [mujoco.mjtGeom.mjGEOM_SPHERE] + [mujoco.mjtGeom.mjGEOM_BOX] * 3 \
        + [mujoco.mjtGeom.mjGEOM_SPHERE]
    np.testing.assert_allclose(g[0]["pos"], [0.535, 0.36, 0.03])
    assert g[0]["size"][0] == pytest.approx(0.033, abs=1e-12)
    for x, pos, size in zip(g[1:4], ([0.38, 0.55, 0], [0.38, 0.66, 0], [0.44, 0.605, 0]),
                            ([0.063, 0.008, 0.063], [0.063, 0.008, 0.063], [0.008, 0.063, 0.063])):
        np.testing.assert_allclose(x["pos"], pos, atol=1e-12)
        np.testing.assert_allclose(x["size"], size, atol=1e-12)
        np.testing.assert_allclose(x["quat"], [1, 0, 0, 0])
        assert (x["body"], x["contype"], x["conaffinity"]) == (0, 0, 1)
    assert g[4]["body"] == 1 and g[4]["size"][0] == 0.002
    np.testing.assert_allclose(m.key_qpos[0], [0.6, 0.25, 0.05])
    np.testing.assert_allclose(m.site_pos[0], [0.37, 0.6, 0.0])
    # The robot starts at the keyframe and a motor pushes along its own axis only.
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.ctrl[:] = [0.0, 0.0, 1.0]
    mujoco.mj_step(m, d, nstep=10)
    assert d.qpos[0] == 0.6 and d.qpos[1] == 0.25 and d.qpos[2] > 0.05
    assert d.qvel[2] == pytest.approx(1e-3, rel=1e-9)  # a = u/M over 1 ms


def urdf_rotation(roll, pitch, yaw):
    """R = Rz(yaw)·Ry(pitch)·Rx(roll), written out here independently of forcenav."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


TURNED_BOX = """
name = "turned-box"
start = [-0.5, 0.0, 0.0]
goal = [0.5, 0.0, 0.0]
[[world.obstacles]]
kind = "box"
center = [0.2, 0.1, -0.1]
half_extents = [0.09, 0.03, 0.01]
rounding = 0.01
rpy = [{!r}, {!r}, {!r}]
[field]
kind = "quadratic"
"""


@pytest.mark.parametrize("rpy", [(0.3, -0.5, 1.1), (-2.0, 1.2, 3.0), (0.0, 0.0, np.pi / 2)])
def test_a_box_turned_by_rpy_is_turned_as_forcenav_turns_it(forcenav_bin, tmp_path, rpy):
    scenario = tmp_path / "turned.toml"
    scenario.write_text(TURNED_BOX.format(*rpy))
    m = export(forcenav_bin, scenario, tmp_path / "turned.xml")
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    box = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "obstacle0")
    np.testing.assert_allclose(d.geom_xpos[box], [0.2, 0.1, -0.1])
    np.testing.assert_allclose(m.geom_size[box], [0.098, 0.038, 0.018], atol=1e-12)
    np.testing.assert_allclose(d.geom_xmat[box].reshape(3, 3), urdf_rotation(*rpy), atol=1e-9)
    # And the quaternion is MuJoCo's w x y z of that rotation (w ≥ 0).
    q = m.geom_quat[box]
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, q)
    np.testing.assert_allclose(mat.reshape(3, 3), urdf_rotation(*rpy), atol=1e-9)
    assert q[0] >= 0
