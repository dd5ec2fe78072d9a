"""`forcenav export mjcf` (the built CLI) against the hand-written MuJoCo model: fig05 exported
and loaded by MuJoCo has the bodies, joints, actuators, geoms (types, placements, sizes,
compliance), timestep and integrator of examples/mujoco/fig05_point_mass.xml, and
examples/mujoco/mujoco_fig05.py's closed loop on it gives the same episodes as on the
hand-written file."""

import importlib.util
import pathlib
import subprocess

import mujoco
import numpy as np
import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "mujoco"
HAND_WRITTEN = EXAMPLES / "fig05_point_mass.xml"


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
