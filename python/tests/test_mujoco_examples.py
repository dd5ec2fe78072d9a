"""Both MuJoCo examples (examples/mujoco/) run with no arguments, meet their criteria (exit 0)
and print the comparison table."""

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
