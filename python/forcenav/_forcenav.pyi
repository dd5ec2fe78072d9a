"""Type stubs of the Rust extension forcenav._forcenav."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Scenario = Union[str, os.PathLike[str], Mapping[str, Any]]
Overrides = Optional[Union[Mapping[str, Any], Sequence[str]]]
Vec = Union[Sequence[float], npt.NDArray[np.float64]]

__version__: str

class ScenarioError(ValueError):
    """An invalid scenario; `line`/`column` are 1-based, None when unknown."""

    file: str
    line: Optional[int]
    column: Optional[int]
    field: Optional[str]
    message: str

class SweepError(ValueError):
    """An invalid sweep file; `field` is its entry (`grid."controller.k_f"`, `seeds`, `base`)."""

    file: str
    line: Optional[int]
    column: Optional[int]
    field: Optional[str]
    message: str

class VectorError(ValueError):
    """A vector argument of the wrong shape or length, not numbers, or not finite."""

    argument: str
    expected: int
    shape: Optional[Tuple[int, ...]]

def list_scenarios() -> List[Tuple[str, str]]: ...
def show(scenario: Scenario, set: Overrides = None) -> Dict[str, Any]: ...
def validate(scenario: Scenario, set: Overrides = None) -> List[str]: ...
def _run(scenario: Scenario, set: Overrides = None, every: int = 1) -> Dict[str, Any]: ...
def _sweep(
    path: Union[str, os.PathLike[str]],
    out: Union[str, os.PathLike[str]],
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    resume: bool = False,
    keep_every: Optional[int] = None,
) -> Dict[str, Any]: ...

class Controller:
    """forcenav's controller for a point-mass robot, one control sample per step().

    In a 2-D scenario x, v, f and the returned u are 2-vectors; in a 3-D one (start and goal
    with three components) 3-vectors: ``dim`` says which.
    """

    def __init__(self, scenario: Scenario, set: Overrides = None) -> None: ...
    def step(self, t: float, x: Vec, v: Vec, f: Vec) -> npt.NDArray[np.float64]: ...
    def reset(self) -> None: ...
    @property
    def dim(self) -> int: ...
    @property
    def mode(self) -> str: ...
    @property
    def guards(self) -> Dict[str, float]: ...
    @property
    def episode(self) -> int: ...
    @property
    def info(self) -> Optional[Dict[str, Any]]: ...
    @property
    def period(self) -> float: ...
    @property
    def start(self) -> npt.NDArray[np.float64]: ...
    @property
    def goal(self) -> npt.NDArray[np.float64]: ...
    @property
    def config(self) -> Dict[str, Any]: ...

class ArmController:
    """forcenav's controller for a planar n-link arm, one control sample per step()."""

    def __init__(self, scenario: Scenario, set: Overrides = None) -> None: ...
    def step(self, t: float, q: Vec, qd: Vec, f_tip: Vec) -> npt.NDArray[np.float64]: ...
    def reset(self) -> None: ...
    def tip_position(self, q: Vec) -> npt.NDArray[np.float64]: ...
    @property
    def mode(self) -> str: ...
    @property
    def guards(self) -> Dict[str, float]: ...
    @property
    def episode(self) -> int: ...
    @property
    def info(self) -> Optional[Dict[str, Any]]: ...
    @property
    def period(self) -> float: ...
    @property
    def n(self) -> int: ...
    @property
    def q0(self) -> npt.NDArray[np.float64]: ...
    @property
    def goal(self) -> npt.NDArray[np.float64]: ...
    @property
    def link_lengths(self) -> npt.NDArray[np.float64]: ...
    @property
    def link_masses(self) -> npt.NDArray[np.float64]: ...
    @property
    def link_radius(self) -> float: ...
    @property
    def touched_points(self) -> int: ...
    @property
    def config(self) -> Dict[str, Any]: ...
