"""The MuJoCo examples (examples/mujoco/) run with no arguments, meet their criteria (exit 0)
and print the comparison table; fig05-3d in MuJoCo (on `forcenav export mjcf`'s model, under
the Python Controller) converges with forcenav's episodes."""

import json
import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "mujoco"


@pytest.mark.parametrize("script", ["mujoco_fig05.py", "mujoco_fig12.py"])
def test_mujoco_example_meets_its_criteria(script, tmp_path):
    env = dict(os.environ, FORCENAV_MUJOCO_OUT=str(tmp_path))
    # Run from elsewhere: the script finds its MJCF next to itself.
    p = subprocess.run([sys.executable, str(EXAMPLES / script)], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=300)
    print(p.stdout)
    assert p.returncode == 0, p.stdout + p.stderr
    out = p.stdout
    assert "ok: every criterion holds" in out
    assert "episodes" in out and "disk → Π  disk → Π" in out
    assert out.count("guard     guard") == 2
    assert "K_eff" in out and "converged at (s)" in out


def test_mujoco_fig05_3d_converges_with_forcenavs_episodes(forcenav_bin, tmp_path):
    # The model is written at run time by the CLI under test (FORCENAV_BIN).
    env = dict(os.environ, FORCENAV_MUJOCO_OUT=str(tmp_path), FORCENAV_BIN=str(forcenav_bin))
    p = subprocess.run([sys.executable, str(EXAMPLES / "mujoco_fig05_3d.py")], cwd=tmp_path,
                       env=env, capture_output=True, text=True, timeout=300)
    print(p.stdout)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "ok: every criterion holds" in p.stdout
    with open(tmp_path / "fig05_3d_mujoco.json") as fh:
        res = json.load(fh)
    mj, fn, geo = res["mujoco"], res["forcenav"], res["forcenav_mujoco_geometry"]
    assert res["failures"] == []
    # Converges, with forcenav's sequence of episodes: the sphere, then the Π (named in MuJoCo
    # by the geom its contact reports), each left by the guard.
    assert mj["t_converged"] is not None and fn["t_converged"] == 50.357
    assert [e["obstacle"] for e in mj["episodes"]] == [e["obstacle"] for e in fn["episodes"]] \
        == ["sphere", "Π"]
    assert [e["exit_cause"] for e in mj["episodes"] + fn["episodes"]] == ["guard"] * 4
    assert mj["median_force_error"] <= 0.01
    # The contact is forcenav's spring to 1 % (MuJoCo's impedance makes a pressed contact
    # 1/(1 − 0.01) stiffer).
    assert abs(mj["k_eff"] - 1e4) <= 0.02 * 1e4
    # The README's account of the differences: on the geometry MuJoCo collides with (2 mm
    # edges, no blend) forcenav exits the Π and converges within 0.05 s of MuJoCo, where on its
    # own 5 mm edges it is 0.3–0.5 s earlier.
    assert abs(mj["t_converged"] - geo["t_converged"]) <= 0.05
    assert 0.2 <= mj["t_converged"] - fn["t_converged"] <= 1.0
    for a, b in zip(mj["episodes"], geo["episodes"]):
        assert abs(a["t_hit"] - b["t_hit"]) <= 0.05 and abs(a["t_exit"] - b["t_exit"]) <= 0.05
