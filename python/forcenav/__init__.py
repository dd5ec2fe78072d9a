"""forcenav — hybrid velocity/force control for touch-based robot navigation.

A reference implementation of D. Palejiya and H. G. Tanner, *Hybrid Velocity/Force Control
for Robot Navigation in Compliant Unknown Environments* (Robotica 24(6), 2006), in Rust.

From Python:

- ``forcenav.run(scenario, set=None, every=1)`` runs a scenario in forcenav's own simulator
  and returns a :class:`Run` (trajectory as numpy arrays, events, summary) — the same numbers
  as ``forcenav run`` writes into trajectory.csv, events.csv and summary.json (a 3-D
  scenario's with its z columns);
- ``forcenav.list_scenarios()``, ``forcenav.show(scenario)``, ``forcenav.validate(scenario)``;
- ``forcenav.Controller(scenario)`` and ``forcenav.ArmController(scenario)``: the controller,
  one control sample per ``step`` call, for a plant of your own (MuJoCo, hardware); the point
  robot's takes and returns 2-vectors in the plane, 3-vectors in space (``Controller.dim``);
- ``forcenav.sweep(path, threads=None, out=None, ...)`` runs a sweep file as ``forcenav sweep``
  does and returns a :class:`Sweep` (runs.csv as numpy columns, summary.json as a dict);
- ``forcenav.ScenarioError`` and ``forcenav.SweepError`` (ValueErrors) with ``file``, ``line``,
  ``column``, ``field``; ``forcenav.VectorError`` (a ValueError) for a vector argument of the
  wrong length or shape, with ``argument``, ``expected``, ``shape``.

A scenario is a built-in name (``forcenav.list_scenarios()``), a path to a TOML scenario
file, or a dict with the file's structure (``forcenav.show`` returns one).
"""

from ._forcenav import (
    ArmController,
    Controller,
    ScenarioError,
    SweepError,
    VectorError,
    __version__,
    list_scenarios,
    show,
    validate,
)
from ._run import MODE_NAMES, Run, run
from ._sweep import Sweep, sweep

__all__ = [
    "ArmController",
    "Controller",
    "MODE_NAMES",
    "Run",
    "ScenarioError",
    "Sweep",
    "SweepError",
    "VectorError",
    "__version__",
    "list_scenarios",
    "run",
    "show",
    "sweep",
    "validate",
]
