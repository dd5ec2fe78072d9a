"""forcenav.run and the Run it returns (the numbers come from the Rust extension)."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _forcenav

#: Names of the codes in ``Run.trajectory["mode"]``: 0 is "free" (law (6)), 1 "contact" (law (10)).
MODE_NAMES = ("free", "contact")


class Run:
    """The record of one finished run: what ``forcenav run`` writes, as Python objects.

    Attributes
    ----------
    trajectory : dict[str, numpy.ndarray]
        One 1-D array per trajectory.csv column, in the file's order (``columns``): float64,
        except ``mode``, int8 codes into ``MODE_NAMES`` (0 free, 1 contact). Row k holds the
        state and the measured force at t_k and the mode after the supervisor's update at t_k;
        arm runs add q1..qn, qd1..qdn, tau1..taun. A 3-D scenario's run has the 3-D file's
        columns, three components per vector (x, y, z, vx, vy, vz, fx, fy, fz, ..., grad_z,
        eta_z, tau_z, uz).
    columns : list[str]
        The column names in trajectory.csv's order.
    events : list[dict]
        One dict per contact episode with events.csv's columns (None where the file is empty);
        in 3-D with z_hit, z_exit and eta_exit_z.
    summary : dict
        summary.json (the same keys and values; ``wall_time_s`` is this run's).
    stability : dict
        stability.json: the multiple-Lyapunov monitor's account.
    """

    __slots__ = ("trajectory", "columns", "events", "summary", "stability")

    def __init__(self, raw: Mapping[str, Any]) -> None:
        self.columns: List[str] = list(raw["columns"])
        self.trajectory: Dict[str, np.ndarray] = dict(raw["trajectory"])
        self.events: List[Dict[str, Any]] = list(raw["events"])
        self.summary: Dict[str, Any] = dict(raw["summary"])
        self.stability: Dict[str, Any] = dict(raw["stability"])

    @property
    def mode_names(self) -> Sequence[str]:
        """The names of the ``mode`` codes: ("free", "contact")."""
        return MODE_NAMES

    @property
    def modes(self) -> np.ndarray:
        """The ``mode`` column as strings ("free"/"contact")."""
        return np.asarray(MODE_NAMES, dtype=object)[self.trajectory["mode"]]

    @property
    def termination(self) -> str:
        """Why the run ended: converged, horizon, diverged, left_workspace, zeno, unreachable."""
        return str(self.summary["termination"])

    def __len__(self) -> int:
        return int(self.trajectory["t"].shape[0])

    def to_pandas(self):
        """The trajectory as a pandas DataFrame (``mode`` as a categorical of its names).

        Raises ImportError when pandas is not installed.
        """
        import pandas as pd

        data = dict(self.trajectory)
        data["mode"] = pd.Categorical.from_codes(data["mode"], categories=list(MODE_NAMES))
        return pd.DataFrame(data, columns=self.columns)

    def to_polars(self):
        """The trajectory as a polars DataFrame (``mode`` as an Enum of its names).

        Raises ImportError when polars is not installed.
        """
        import polars as pl

        cols = {}
        for name in self.columns:
            if name == "mode":
                cols[name] = pl.Series(name, self.modes.tolist(), dtype=pl.Enum(list(MODE_NAMES)))
            else:
                cols[name] = pl.Series(name, self.trajectory[name])
        return pl.DataFrame(cols)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<forcenav.Run {s.get('scenario')}: {s.get('termination')}, {len(self)} rows, "
            f"{s.get('episodes')} episodes>"
        )


Scenario = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def run(
    scenario: Scenario,
    set: Optional[Union[Mapping[str, Any], Sequence[str]]] = None,
    every: int = 1,
) -> Run:
    """Run a scenario in forcenav's simulator to its end and return its :class:`Run`.

    Parameters
    ----------
    scenario : str, os.PathLike or dict
        A built-in name (``forcenav.list_scenarios()``, e.g. ``"fig05-disk-pi"``), a path to a
        TOML scenario file, or a dict with the file's structure (``forcenav.show`` returns one).
        A 3-D scenario (start and goal with three components, e.g.
        ``scenarios/space/fig05-3d.toml``) runs in space.
    set : dict or list of str, optional
        Overrides, as ``--set`` on the command line: ``{"controller.k_d_contact": 40,
        "sim.horizon": 200}`` or ``["controller.k_d_contact=40"]``. A str value is TOML as
        written (a bare word is a string).
    every : int
        Keep every ``every``-th row of the trajectory (and always the rows where the mode
        changes), as ``forcenav run --every``.

    Returns
    -------
    Run
        ``run.trajectory`` (numpy arrays per trajectory.csv column), ``run.events``,
        ``run.summary``, ``run.stability``; ``run.to_pandas()`` / ``run.to_polars()``.
        For the same scenario and seed the numbers are the CLI's, bit for bit.

    Raises
    ------
    ScenarioError
        The scenario is unknown or invalid (attributes ``file``, ``line``, ``column``,
        ``field``, ``message``).
    ValueError
        ``every`` < 1.

    The run itself releases the GIL: other Python threads go on while it steps.

    Example
    -------
    >>> import forcenav
    >>> r = forcenav.run("fig05-disk-pi", every=100)
    >>> r.summary["termination"], [e["exit_cause"] for e in r.events]
    ('converged', ['guard', 'guard'])
    """
    return Run(_forcenav._run(scenario, set, every))
