"""forcenav.sweep: the CLI's sweep engine from Python — runs.csv and summary.json equal to
`forcenav sweep`'s, the same table whatever the thread count, typed columns, errors naming the
sweep file's field, out=None leaving nothing behind, resume, shards, kept runs, the GIL."""

import csv
import json
import math
import subprocess
import tempfile
import threading

import numpy as np
import pytest

import forcenav

# A 2 × 2 grid over fig05's world, 2 noise seeds per point (8 runs), 12 s each: long enough
# for the disk episode (hit ≈ 1.3 s, guard exit ≈ 10 s in the full run) to start and, for some
# points, end, so that the contact and episode columns are not all zero.
SWEEP = """\
base = "fig05-disk-pi"
seeds = 2
seed = 5
[set]
"sim.horizon" = 12.0
"sensor.noise_sigma" = 0.01
[grid]
"controller.k_f" = [0.05, 0.1]
"world.obstacles[0].radius" = [0.03, 0.05]
"""

INTS = ("index", "seed", "episodes", "guard_exits", "contact_lost_exits", "switches")
FLOATS = ("t_converged", "final_distance", "peak_force", "max_penetration", "contact_time",
          "spurious_contact_time", "spurious_contact_share", "sim_time", "wall_s")


@pytest.fixture
def sweep_file(tmp_path):
    p = tmp_path / "tiny.toml"
    p.write_text(SWEEP)
    return p


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def cli_sweep(forcenav_bin, sweep_file, out, *args):
    p = subprocess.run([str(forcenav_bin), "sweep", str(sweep_file), "--out", str(out), *args],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return out


def assert_same_table(a, b, skip=("wall_s",)):
    assert a.columns == b.columns
    for name in a.columns:
        if name in skip:
            continue
        x, y = a.runs[name], b.runs[name]
        assert x.dtype == y.dtype, name
        if x.dtype == np.float64:
            # Bit for bit, NaN (an empty cell) included.
            assert x.tobytes() == y.tobytes(), name
        else:
            assert list(x) == list(y), name


def test_sweep_gives_the_clis_runs_csv_and_summary(forcenav_bin, sweep_file, tmp_path):
    cli = cli_sweep(forcenav_bin, sweep_file, tmp_path / "cli", "--threads", "2")
    s = forcenav.sweep(sweep_file, threads=2, out=tmp_path / "py")
    header, rows = read_csv(cli / "runs.csv")
    assert s.columns == header
    assert len(s) == len(rows) == 8
    assert list(s.runs["index"]) == list(range(8))
    for k, name in enumerate(header):
        text = [r[k] for r in rows]
        got = s.runs[name]
        assert got.ndim == 1 and got.shape[0] == 8, name
        if name == "wall_s":
            assert got.dtype == np.float64 and np.all(got > 0)
            continue
        if got.dtype == np.float64:
            want = np.array([float(t) if t else math.nan for t in text])
            assert got.tobytes() == want.tobytes(), name
        elif got.dtype == np.int64:
            assert list(got) == [int(t) for t in text], name
        else:
            assert list(got) == text, name
    # Not trivially equal: the table varies over the grid and holds contact.
    assert len(set(s.runs["peak_force"])) > 1
    assert s.runs["episodes"].max() >= 1
    # summary.json (and sweep.json) store the build; its commit is HEAD when each was built,
    # and in a shared tree HEAD may move between building the extension and the CLI.
    cli_summary = json.loads((cli / "summary.json").read_text())
    nobuild = lambda d: {k: v for k, v in d.items() if k != "build"}  # noqa: E731
    assert nobuild(s.summary) == nobuild(cli_summary)
    assert s.summary["build"] == s.meta["build"]
    assert s.summary["build"]["version"] == cli_summary["build"]["version"] == forcenav.__version__
    # The Python run wrote the CLI's files: runs.csv equal apart from wall_s, summary.json
    # byte for byte but the build, sweep.json with the same hash, keys, values and version.
    py_header, py_rows = read_csv(tmp_path / "py" / "runs.csv")
    wall = header.index("wall_s")
    strip = lambda rs: [r[:wall] + r[wall + 1:] for r in rs]  # noqa: E731
    assert py_header == header and strip(py_rows) == strip(rows)
    py_text = (tmp_path / "py" / "summary.json").read_text()
    cli_text = (cli / "summary.json").read_text()
    same_build = py_text.replace(s.summary["build"]["commit"], cli_summary["build"]["commit"])
    assert same_build == cli_text
    cli_meta = json.loads((cli / "sweep.json").read_text())
    assert s.meta["sweep_hash"] == cli_meta["sweep_hash"]
    assert s.meta["build"]["version"] == cli_meta["build"]["version"] == forcenav.__version__
    assert nobuild(s.meta) == nobuild(cli_meta)
    assert s.out == tmp_path / "py"
    assert s.report["ran"] == 8 and s.report["summary_written"]


def test_threads_1_and_2_give_the_same_table(sweep_file):
    one = forcenav.sweep(sweep_file, threads=1)
    two = forcenav.sweep(sweep_file, threads=2)
    assert_same_table(one, two)
    assert one.summary == two.summary


def test_columns_are_typed(sweep_file):
    s = forcenav.sweep(sweep_file, threads=2)
    for name in INTS:
        assert s.runs[name].dtype == np.int64, name
    for name in FLOATS:
        assert s.runs[name].dtype == np.float64, name
    # world is empty without [worlds]: NaN, as pandas reads an all-empty column.
    assert s.runs["world"].dtype == np.float64 and np.isnan(s.runs["world"]).all()
    assert s.runs["termination"].dtype == object
    assert all(isinstance(t, str) for t in s.runs["termination"])
    assert set(s.runs["termination"]) <= {"converged", "horizon", "diverged", "left_workspace",
                                          "zeno", "unreachable"}
    # Grid columns typed as their TOML values; the last key varies fastest, then the seeds.
    assert s.runs["controller.k_f"].dtype == np.float64
    assert list(s.runs["controller.k_f"]) == [0.05] * 4 + [0.1] * 4
    assert list(s.runs["world.obstacles[0].radius"]) == [0.03, 0.03, 0.05, 0.05] * 2
    assert list(s.runs["seed"]) == [5, 6] * 4
    assert s.keys == ["controller.k_f", "world.obstacles[0].radius"]
    assert s.summary["overall"]["runs"] == 8
    assert "8 runs" in repr(s)


def test_out_none_leaves_no_directory(sweep_file, tmp_path, monkeypatch):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    s = forcenav.sweep(sweep_file, threads=2)
    assert s.out is None and len(s) == 8
    assert list(tmp.iterdir()) == []
    # Also when the sweep fails.
    bad = tmp_path / "bad.toml"
    bad.write_text(SWEEP.replace("seeds = 2", "seeds = 0"))
    with pytest.raises(forcenav.SweepError):
        forcenav.sweep(bad)
    assert list(tmp.iterdir()) == []


def test_a_misspelt_grid_key_names_the_field(sweep_file, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SWEEP.replace('"controller.k_f"', '"controller.k_ff"'))
    out = tmp_path / "out"
    with pytest.raises(forcenav.SweepError) as ei:
        forcenav.sweep(bad, out=out)
    e = ei.value
    assert isinstance(e, ValueError)
    assert e.file == str(bad)
    assert e.field == 'grid."controller.k_ff"'
    assert (e.line, e.column) == (8, 1)
    assert "did you mean `k_f`" in e.message
    assert 'field `grid."controller.k_ff"` (line 8, column 1)' in str(e)
    assert not out.exists()  # nothing runs, nothing is written


def test_an_unknown_top_level_key_names_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SWEEP.replace("seeds = 2", "seedz = 2"))
    with pytest.raises(forcenav.SweepError) as ei:
        forcenav.sweep(bad)
    assert ei.value.field == "seedz" and ei.value.line == 2
    assert "did you mean `seed`" in ei.value.message


def test_an_invalid_value_names_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SWEEP.replace("[0.05, 0.1]", "[0.05, -1.0]"))
    with pytest.raises(forcenav.SweepError) as ei:
        forcenav.sweep(bad)
    e = ei.value
    assert e.field == 'grid."controller.k_f"' and e.line == 8
    assert "grid point 2" in e.message and "positive" in e.message


def test_bad_arguments(sweep_file, tmp_path):
    with pytest.raises(ValueError, match="threads"):
        forcenav.sweep(sweep_file, threads=0)
    with pytest.raises(ValueError, match="below N"):
        forcenav.sweep(sweep_file, shard="2/2")
    with pytest.raises(ValueError, match="resume needs out"):
        forcenav.sweep(sweep_file, resume=True)
    with pytest.raises(ValueError, match="keep_runs needs out"):
        forcenav.sweep(sweep_file, keep_runs=True)
    with pytest.raises(ValueError, match="every"):
        forcenav.sweep(sweep_file, out=tmp_path / "k", keep_runs=True, every=0)
    with pytest.raises(OSError):
        forcenav.sweep(tmp_path / "missing.toml")


def test_resume_and_a_directory_in_the_way(sweep_file, tmp_path):
    out = tmp_path / "out"
    first = forcenav.sweep(sweep_file, threads=2, out=out)
    with pytest.raises(ValueError, match="holds a sweep already"):
        forcenav.sweep(sweep_file, out=out)
    again = forcenav.sweep(sweep_file, out=out, resume=True)
    assert again.report["ran"] == 0 and again.report["done_before"] == 8
    assert_same_table(first, again, skip=())


def test_shards_cover_the_sweep(sweep_file, tmp_path):
    whole = forcenav.sweep(sweep_file, threads=2)
    a = forcenav.sweep(sweep_file, shard="0/2", out=tmp_path / "a")
    b = forcenav.sweep(sweep_file, shard=(1, 2), out=tmp_path / "b")
    assert a.summary is None and b.summary is None
    assert list(a.runs["index"]) == [0, 2, 4, 6] and list(b.runs["index"]) == [1, 3, 5, 7]
    for name in whole.columns:
        if name == "wall_s":
            continue
        merged = np.empty_like(whole.runs[name])
        merged[0::2], merged[1::2] = a.runs[name], b.runs[name]
        if merged.dtype == np.float64:
            assert merged.tobytes() == whole.runs[name].tobytes(), name
        else:
            assert list(merged) == list(whole.runs[name]), name


def test_keep_runs_writes_each_runs_directory(sweep_file, tmp_path):
    s = forcenav.sweep(sweep_file, threads=2, out=tmp_path / "k", keep_runs=True, every=100)
    for i in range(8):
        d = tmp_path / "k" / "runs" / str(i)
        summary = json.loads((d / "summary.json").read_text())
        assert summary["termination"] == s.runs["termination"][i]
        assert summary["max_force"] == s.runs["peak_force"][i]
        assert (d / "trajectory.csv").exists() and (d / "events.csv").exists()


def test_the_sweep_releases_the_gil(sweep_file):
    # While the sweep runs in a worker thread this thread keeps executing Python; with the
    # GIL held it could not count until the sweep returned.
    done = []
    worker = threading.Thread(target=lambda: done.append(forcenav.sweep(sweep_file, threads=1)))
    n = 0
    worker.start()
    while worker.is_alive():
        n += 1
    worker.join()
    assert done and len(done[0]) == 8
    assert n > 10_000, n


def test_to_pandas_or_import_error(sweep_file):
    # pandas is not a test requirement: without it to_pandas raises ImportError.
    s = forcenav.sweep(sweep_file, threads=2)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError):
            s.to_pandas()
        return
    df = s.to_pandas()
    assert list(df.columns) == s.columns and len(df) == 8
    assert df["seed"].dtype == np.int64 and df["termination"].dtype == object


def test_help_is_useful():
    doc = forcenav.sweep.__doc__
    for word in ("threads", "out", "shard", "resume", "keep_runs", "SweepError", "GIL",
                 "runs.csv", "summary.json"):
        assert word in doc, word
    assert "field" in forcenav.SweepError.__doc__


def test_grid_columns_are_typed_as_their_values(tmp_path):
    p = tmp_path / "kinds.toml"
    p.write_text('''\
base = "fig05-disk-pi"
[set]
"sim.horizon" = 0.5
[grid]
"controller.contact_recovery" = ["none", "robust"]
"sim.plant_substeps" = [10, 20]
"start" = [[0.3, 0.55], [0.31, 0.55]]
''')
    s = forcenav.sweep(p, threads=2)
    rec, sub, start = (s.runs[k] for k in s.keys)
    assert rec.dtype == object and list(rec) == ["none"] * 4 + ["robust"] * 4
    assert sub.dtype == np.int64 and list(sub) == [10, 10, 20, 20] * 2
    # A list value stays the text runs.csv holds.
    assert start.dtype == object and list(start[:2]) == ["[0.3, 0.55]", "[0.31, 0.55]"]
