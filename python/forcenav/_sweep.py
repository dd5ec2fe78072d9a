"""forcenav.sweep and the Sweep it returns (the sweep itself is forcenav_lab::sweep, in Rust)."""

from __future__ import annotations

import math
import os
import pathlib
import shutil
import tempfile
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _forcenav

#: runs.csv columns holding integers (float64 with NaN where a cell is empty, as pandas reads
#: them: ``world`` without ``[worlds]``).
INT_COLUMNS = ("index", "seed", "world", "episodes", "guard_exits", "contact_lost_exits", "switches")
#: runs.csv columns holding floats (NaN where a cell is empty: ``t_converged`` of a run that
#: never converged, ``spurious_contact_share`` of a run without contact).
FLOAT_COLUMNS = (
    "t_converged",
    "final_distance",
    "peak_force",
    "max_penetration",
    "contact_time",
    "spurious_contact_time",
    "spurious_contact_share",
    "sim_time",
    "wall_s",
)
#: runs.csv columns holding text (numpy object arrays of str).
STR_COLUMNS = ("termination", "family")


def _ints(cells: Sequence[str]) -> np.ndarray:
    if all(cells):
        return np.array([int(c) for c in cells], dtype=np.int64)
    return np.array([float(c) if c else math.nan for c in cells], dtype=np.float64)


def _floats(cells: Sequence[str]) -> np.ndarray:
    # Rust writes the shortest text that reads back to the same f64, so float() is exact.
    return np.array([float(c) if c else math.nan for c in cells], dtype=np.float64)


def _strs(cells: Sequence[str]) -> np.ndarray:
    a = np.empty(len(cells), dtype=object)
    a[:] = list(cells)
    return a


def _toml_kind(texts: Sequence[str]) -> str:
    """"int", "float", "bool" or "str": the type every one of a grid key's TOML values has."""

    def kind(t: str) -> str:
        t = t.strip()
        if t in ("true", "false"):
            return "bool"
        try:
            int(t.replace("_", ""), 0)
            return "int"
        except ValueError:
            pass
        try:
            float(t.replace("_", ""))
            return "float"
        except ValueError:
            return "str"

    kinds = {kind(t) for t in texts}
    if kinds == {"int"}:
        return "int"
    if kinds <= {"int", "float"} and kinds:
        return "float"
    if kinds == {"bool"}:
        return "bool"
    return "str"


def _grid_column(cells: Sequence[str], toml_values: Sequence[str]) -> np.ndarray:
    kind = _toml_kind(toml_values)
    try:
        if kind == "int":
            return np.array([int(c) for c in cells], dtype=np.int64)
        if kind == "float":
            return np.array([float(c) for c in cells], dtype=np.float64)
        if kind == "bool":
            return np.array([c == "true" for c in cells], dtype=bool)
    except ValueError:
        pass
    return _strs(cells)


class Sweep:
    """The result of one sweep: runs.csv as numpy columns, summary.json and sweep.json as dicts.

    Attributes
    ----------
    runs : dict[str, numpy.ndarray]
        One 1-D array per runs.csv column, in the file's order (``columns``), rows in index
        order: ``index``, ``seed``, ``episodes``, ``guard_exits``, ``contact_lost_exits``,
        ``switches`` int64; ``world`` int64 with ``[worlds]`` (float64 NaN without, as pandas
        reads an empty column); ``reachable`` bool; ``termination`` and ``family`` object
        arrays of str; the float columns float64 with NaN for an empty cell (``t_converged``
        of a run that never converged, ``spurious_contact_share`` without contact); each grid
        key's column int64, float64, bool or str as its TOML values in the sweep file are.
        Every number is runs.csv's, bit for bit (Rust's shortest round-trip text).
    columns : list[str]
        runs.csv's header.
    keys : list[str]
        The grid keys (``meta["keys"]``).
    summary : dict or None
        summary.json (success rates with 95 % Wilson intervals, quantiles, terminations, per
        grid point and overall); None for a shard that does not complete the sweep.
    meta : dict
        sweep.json: the sweep hash, the build (version and commit), keys, values, shard.
    report : dict
        This call: ``done_before`` (runs already in runs.csv when resuming), ``ran``, ``slice``,
        ``dropped_torn_line``, ``summary_written``, ``terminations`` [(name, count)].
    out : pathlib.Path or None
        The sweep directory, or None when ``out`` was not given (the temporary directory is
        removed; everything is held here).
    """

    __slots__ = ("runs", "columns", "keys", "summary", "meta", "report", "out")

    def __init__(self, raw: Mapping[str, Any], out: Optional[pathlib.Path]) -> None:
        self.columns: List[str] = list(raw["header"])
        self.meta: Dict[str, Any] = dict(raw["meta"])
        self.keys: List[str] = list(self.meta["keys"])
        self.summary: Optional[Dict[str, Any]] = (
            dict(raw["summary"]) if raw["summary"] is not None else None
        )
        self.report: Dict[str, Any] = dict(raw["report"])
        self.out = out
        text = raw["columns"]
        values = dict(zip(self.keys, self.meta["values"]))
        runs: Dict[str, np.ndarray] = {}
        for name in self.columns:
            cells = text[name]
            if name in values:
                runs[name] = _grid_column(cells, values[name])
            elif name in INT_COLUMNS:
                runs[name] = _ints(cells)
            elif name in FLOAT_COLUMNS:
                runs[name] = _floats(cells)
            elif name == "reachable":
                runs[name] = np.array([c == "true" for c in cells], dtype=bool)
            else:
                runs[name] = _strs(cells)
        self.runs: Dict[str, np.ndarray] = runs

    def __len__(self) -> int:
        return int(self.runs["index"].shape[0])

    @property
    def success_rate(self) -> Optional[float]:
        """The overall share of runs that answered their world correctly (summary.json: converged,
        or `unreachable` on a generated world whose goal is enclosed), None without a summary."""
        if self.summary is None:
            return None
        return self.summary["overall"]["success_rate"]

    def to_pandas(self):
        """runs.csv as a pandas DataFrame, with the dtypes of ``runs``.

        Raises ImportError when pandas is not installed.
        """
        import pandas as pd

        return pd.DataFrame(self.runs, columns=self.columns)

    def to_polars(self):
        """runs.csv as a polars DataFrame (NaN where a cell is empty; str columns as Utf8).

        Raises ImportError when polars is not installed.
        """
        import polars as pl

        cols = {}
        for name in self.columns:
            a = self.runs[name]
            cols[name] = pl.Series(name, a.tolist() if a.dtype == object else a)
        return pl.DataFrame(cols)

    def __repr__(self) -> str:
        terms = ", ".join(f"{t} {n}" for t, n in self.report.get("terminations", []))
        return (
            f"<forcenav.Sweep {self.meta.get('sweep_file')}: {len(self)} runs"
            f"{' (' + terms + ')' if terms else ''}>"
        )


PathArg = Union[str, "os.PathLike[str]"]


def sweep(
    path: PathArg,
    threads: Optional[int] = None,
    out: Optional[PathArg] = None,
    shard: Optional[Union[str, Tuple[int, int]]] = None,
    resume: bool = False,
    keep_runs: bool = False,
    every: int = 1,
) -> Sweep:
    """Run a sweep file, as ``forcenav sweep``, and return its :class:`Sweep` (the runs table).

    The engine is the CLI's (forcenav_lab::sweep): the same runs.csv, summary.json and
    sweep.json, bit for bit apart from runs.csv's ``wall_s``, whatever ``threads``. The file
    format is docs/sweeps.md's (``base``, ``seeds``, ``seed``, ``[set]``, ``[grid]``,
    ``[worlds]``).

    Parameters
    ----------
    path : str or os.PathLike
        The sweep file (TOML).
    threads : int, optional
        Runs in parallel (``--threads``); default: the machine's cores.
    out : str or os.PathLike, optional
        The sweep directory to write (``--out``): it must not exist, be empty, or (with
        ``resume``) hold this sweep. Default: a temporary directory, removed before returning
        (``Sweep.out`` is then None and the results are only in memory).
    shard : str or (int, int), optional
        Only slice ``"I/N"`` (``--shard``; ``(I, N)`` is the same); merge the shards'
        directories with ``forcenav sweep-merge``. ``Sweep.summary`` is None unless the shard
        completes the sweep.
    resume : bool
        Continue the sweep in ``out`` (``--resume``): runs already in runs.csv are kept, a torn
        last line dropped; refused when the sweep file, base scenario or build changed.
    keep_runs : bool
        Also write each run's directory ``out/runs/<index>/`` as ``forcenav run`` does
        (``--keep-runs``), keeping every ``every``-th trajectory row (``--every``).
    every : int
        See ``keep_runs``.

    Returns
    -------
    Sweep
        ``.runs`` (numpy arrays per runs.csv column), ``.summary`` (summary.json), ``.meta``
        (sweep.json), ``.report``, ``.out``; ``.to_pandas()`` / ``.to_polars()``.

    Raises
    ------
    SweepError
        The sweep file is invalid: TOML syntax, an unknown or missing key, a wrong type, an
        unacceptable entry, or a base scenario or grid point that is not a valid scenario
        (attributes ``file``, ``line``, ``column``, ``field``, ``message``). Nothing runs.
    ValueError
        ``threads`` or ``every`` < 1, a bad ``shard``, ``resume``/``keep_runs`` without
        ``out``, or an ``out`` in the way (holding other files, another sweep, or a sweep of
        another build).
    OSError
        Reading or writing the directory.

    The sweep releases the GIL while it runs; a Ctrl-C is noticed only when it returns.

    Example (the 64 runs of the gain map)::

        s = forcenav.sweep("examples/sweeps/gain-map.toml", threads=2)
        df = s.to_pandas()                       # one row per run, runs.csv's columns
        s.summary["overall"]["success_rate"]     # with ["success_wilson95"] its interval
    """
    path = pathlib.Path(os.fspath(path))
    if isinstance(shard, tuple):
        if len(shard) != 2:
            raise ValueError(f"shard: (I, N) or \"I/N\", got {shard!r}")
        shard = f"{shard[0]}/{shard[1]}"
    if shard is not None and not isinstance(shard, str):
        raise TypeError(f"shard: (I, N) or \"I/N\", got {type(shard).__name__}")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)):
        raise TypeError(f"threads must be an int, got {type(threads).__name__}")
    keep_every = None
    if keep_runs:
        keep_every = int(every)
    elif int(every) < 1:
        raise ValueError(f"every must be at least 1, got {every}")
    if out is None:
        if resume:
            raise ValueError("resume needs out: the directory of the sweep to continue")
        if keep_runs:
            raise ValueError("keep_runs needs out: the run directories are written there")
        tmp = pathlib.Path(tempfile.mkdtemp(prefix="forcenav-sweep-"))
        try:
            raw = _forcenav._sweep(path, tmp / "sweep", threads, shard, bool(resume), None)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return Sweep(raw, None)
    outp = pathlib.Path(os.fspath(out))
    raw = _forcenav._sweep(path, outp, threads, shard, bool(resume), keep_every)
    return Sweep(raw, outp)
