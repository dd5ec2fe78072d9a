"""forcenav.run gives the CLI's numbers bit for bit: trajectory.csv, events.csv, summary.json."""

import csv
import json
import subprocess

import numpy as np
import pytest

import forcenav


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def cli_run(forcenav_bin, tmp_path, name, *args, code=0):
    out = tmp_path / name
    p = subprocess.run([str(forcenav_bin), "run", name, "--out", str(out), *args],
                       capture_output=True, text=True)
    assert p.returncode == code, p.stderr
    return out


def assert_trajectory_equal(run, traj_csv):
    header, rows = read_csv(traj_csv)
    assert run.columns == header
    assert len(run) == len(rows)
    cols = list(zip(*rows))
    for name, text in zip(header, cols):
        got = run.trajectory[name]
        if name == "mode":
            assert got.dtype == np.int8
            assert [forcenav.MODE_NAMES[c] for c in got] == list(text)
            continue
        assert got.dtype == np.float64 and got.ndim == 1, name
        want = np.array([float(s) for s in text])
        # Bit for bit: the CLI writes the shortest text that reads back to the same f64.
        same = (got.view(np.uint64) == want.view(np.uint64)) | (np.isnan(got) & np.isnan(want))
        assert same.all(), f"{name}: first difference at row {np.argmin(same)}"


def assert_events_equal(run, events_csv):
    header, rows = read_csv(events_csv)
    assert len(run.events) == len(rows)
    for ev, row in zip(run.events, rows):
        assert list(ev) == header
        for key, text in zip(header, row):
            v = ev[key]
            if v is None:
                assert text == "", key
            elif isinstance(v, bool):
                assert text == str(v).lower(), key
            elif isinstance(v, str):
                assert v == text, key
            else:
                assert float(v) == float(text), key


def assert_summary_equal(run, summary_json):
    with open(summary_json) as fh:
        want = json.load(fh)
    got = dict(run.summary)
    assert set(got) == set(want)
    got.pop("wall_time_s")
    want.pop("wall_time_s")
    assert json.dumps(got, sort_keys=True) == json.dumps(want, sort_keys=True)


def test_fig05_run_equals_the_cli_bit_for_bit(forcenav_bin, tmp_path):
    out = cli_run(forcenav_bin, tmp_path, "fig05-disk-pi")
    run = forcenav.run("fig05-disk-pi")
    assert run.summary["termination"] == "converged"
    assert_trajectory_equal(run, out / "trajectory.csv")
    assert_events_equal(run, out / "events.csv")
    assert_summary_equal(run, out / "summary.json")
    with open(out / "stability.json") as fh:
        assert run.stability == json.load(fh)


def test_fig05_3d_run_equals_the_cli_bit_for_bit(forcenav_bin, tmp_path, root):
    # A 3-D scenario: trajectory.csv's 3-D columns, events.csv's with z, summary and stability.
    scenario = str(root / "scenarios" / "space" / "fig05-3d.toml")
    out = tmp_path / "fig05-3d"
    p = subprocess.run([str(forcenav_bin), "run", scenario, "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    run = forcenav.run(scenario)
    assert run.summary["termination"] == "converged"
    assert run.summary["t_converged"] == 50.357
    assert run.columns[2:11] == ["x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"]
    assert {"grad_z", "eta_z", "tau_z", "uz"} <= set(run.columns)
    assert_trajectory_equal(run, out / "trajectory.csv")
    assert [list(e)[2:5] for e in run.events] == [["x_hit", "y_hit", "z_hit"]] * 2
    assert_events_equal(run, out / "events.csv")
    assert [e["exit_cause"] for e in run.events] == ["guard", "guard"]
    assert_summary_equal(run, out / "summary.json")
    with open(out / "stability.json") as fh:
        assert run.stability == json.load(fh)
    # every and set as on the command line.
    out = tmp_path / "fig05-3d-short"
    p = subprocess.run([str(forcenav_bin), "run", scenario, "--out", str(out), "--every", "7",
                        "--set", "sim.horizon=5"], capture_output=True, text=True)
    assert p.returncode == 1, p.stderr
    run = forcenav.run(scenario, set={"sim.horizon": 5}, every=7)
    assert run.termination == "horizon"
    assert_trajectory_equal(run, out / "trajectory.csv")
    assert_events_equal(run, out / "events.csv")


def test_arm_run_with_every_and_set_equals_the_cli(forcenav_bin, tmp_path):
    out = cli_run(forcenav_bin, tmp_path, "fig12-arm-disk-pi", "--every", "25",
                  "--set", "sim.horizon=8", "--set", "controller.k_i=0.03", code=1)
    run = forcenav.run("fig12-arm-disk-pi", set={"sim.horizon": 8, "controller.k_i": 0.03},
                       every=25)
    assert run.columns[-9:] == ["q1", "q2", "q3", "qd1", "qd2", "qd3", "tau1", "tau2", "tau3"]
    assert_trajectory_equal(run, out / "trajectory.csv")
    assert_events_equal(run, out / "events.csv")
    assert_summary_equal(run, out / "summary.json")


def test_the_cli_exit_code_1_run_is_returned_not_raised(forcenav_bin, tmp_path):
    # A run that does not converge is a result, not an error: the CLI exits 1, run() returns.
    out = tmp_path / "short"
    p = subprocess.run([str(forcenav_bin), "run", "fig05-disk-pi", "--out", str(out),
                        "--set", "sim.horizon=2"], capture_output=True, text=True)
    assert p.returncode == 1
    run = forcenav.run("fig05-disk-pi", set=["sim.horizon=2"])
    assert run.summary["termination"] == "horizon"
    assert_trajectory_equal(run, out / "trajectory.csv")


@pytest.mark.parametrize("pandas_or_polars", ["pandas", "polars"])
def test_to_dataframe_when_installed(pandas_or_polars):
    run = forcenav.run("fig05-disk-pi", set={"sim.horizon": 0.5})
    try:
        __import__(pandas_or_polars)
    except ImportError:
        with pytest.raises(ImportError):
            getattr(run, f"to_{pandas_or_polars}")()
        return
    df = getattr(run, f"to_{pandas_or_polars}")()
    assert list(df.columns) == run.columns
    assert len(df) == len(run)
