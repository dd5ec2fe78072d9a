"""list_scenarios, show, validate, run's arguments, and the errors they raise."""

import threading

import numpy as np
import pytest

import forcenav


def test_list_scenarios_has_the_paper_worlds():
    names = dict(forcenav.list_scenarios())
    assert "fig05-disk-pi" in names and "fig12-arm-disk-pi" in names
    assert "Π" in names["fig05-disk-pi"]


def test_show_is_the_resolved_scenario_and_round_trips_through_run():
    spec = forcenav.show("fig05-disk-pi")
    assert spec["name"] == "fig05-disk-pi"
    assert spec["world"]["stiffness"] == 1e4
    assert spec["controller"]["f_d"] == 0.1
    assert spec["sim"]["control_rate"] == 1000.0
    # Every default is present: keys the file does not write.
    assert "converge_tol" in spec["sim"]
    a = forcenav.run("fig05-disk-pi", set={"sim.horizon": 3.0})
    spec["sim"]["horizon"] = 3.0
    b = forcenav.run(spec)
    for name in a.columns:
        np.testing.assert_array_equal(a.trajectory[name], b.trajectory[name])
    assert forcenav.show("fig05-disk-pi", set={"controller.k_f": 0.06})["controller"]["k_f"] == 0.06


def test_validate_returns_the_warnings():
    assert forcenav.validate("fig05-disk-pi") == []
    # k_f = 0.041 < k_i + k_d/K = 0.043 breaks (23).
    w = forcenav.validate("fig05-disk-pi", set={"controller.k_f": 0.041})
    assert w and any("k_f" in s or "K_F" in s or "(23)" in s for s in w), w


def test_a_bad_value_in_a_file_names_file_line_and_field(tmp_path):
    text = forcenav_toml_with("stiffness = 1e4", "stiffness = -5.0")
    p = tmp_path / "bad.toml"
    p.write_text(text)
    line = 1 + text.splitlines().index("stiffness = -5.0")
    for call in (forcenav.run, forcenav.show, forcenav.validate, forcenav.Controller):
        with pytest.raises(forcenav.ScenarioError) as e:
            call(str(p))
        err = e.value
        assert isinstance(err, ValueError)
        assert err.file == str(p)
        assert err.field == "world.stiffness"
        assert err.line == line
        assert str(p) in str(err) and "world.stiffness" in str(err) and f"line {line}" in str(err)


def test_an_unknown_key_is_a_parse_error_with_its_line(tmp_path):
    text = forcenav_toml_with("k_f = 0.05", "k_ff = 0.05")
    p = tmp_path / "typo.toml"
    p.write_text(text)
    with pytest.raises(forcenav.ScenarioError) as e:
        forcenav.show(p)  # os.PathLike works too
    assert e.value.line == 1 + text.splitlines().index("k_ff = 0.05")
    assert "k_ff" in e.value.message


def test_unknown_scenario_and_bad_overrides():
    with pytest.raises(forcenav.ScenarioError) as e:
        forcenav.run("no-such-scenario")
    assert e.value.file == "no-such-scenario" and e.value.line is None
    with pytest.raises(forcenav.ScenarioError) as e:
        forcenav.run("fig05-disk-pi", set={"controller.no_such_gain": 1.0})
    with pytest.raises(forcenav.ScenarioError) as e:
        forcenav.run("fig05-disk-pi", set={"sim.control_rate": float("nan")})
    assert e.value.field == "sim.control_rate"
    with pytest.raises(TypeError):
        forcenav.run("fig05-disk-pi", set={"sim.horizon": object()})
    with pytest.raises(ValueError):
        forcenav.run("fig05-disk-pi", every=0)
    with pytest.raises(TypeError):
        forcenav.run(42)


def test_the_run_releases_the_gil():
    # While a run steps in a worker thread, this thread keeps executing Python: with the GIL
    # held for the whole run it could not count while the worker is alive (it would wait for
    # the run to return).
    done = []
    worker = threading.Thread(target=lambda: done.append(forcenav.run("fig05-disk-pi", every=1000)))
    n = 0
    worker.start()
    while worker.is_alive():
        n += 1
    worker.join()
    assert done and done[0].summary["termination"] == "converged"
    assert n > 100_000, n


def test_help_is_useful():
    doc = forcenav.run.__doc__
    for word in ("scenario", "set", "every", "trajectory", "ScenarioError", "GIL"):
        assert word in doc
    assert "period" in forcenav.Controller.step.__doc__ and "ValueError" in forcenav.Controller.step.__doc__
    assert "f_tip" in forcenav.ArmController.step.__doc__


def forcenav_toml_with(old, new):
    """fig05's scenario file with one line replaced."""
    import pathlib

    root = pathlib.Path(__file__).resolve().parents[2]
    text = (root / "scenarios" / "paper" / "fig05-disk-pi.toml").read_text()
    assert old in text.splitlines()
    return "\n".join(new if l == old else l for l in text.splitlines()) + "\n"
