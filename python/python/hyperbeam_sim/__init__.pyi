"""hyperbeam from Python: scenarios, frozen-time modes and time-domain runs with numpy arrays."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULT_SPEED_OF_SOUND_M_S: float
"""The speed of sound (m/s) where the flight state gives none (the CLI's default)."""

class ScenarioError(Exception):
    """Bad input: names the file, the key and the allowed range (the CLI's exit-2 message)."""

class NumericalError(Exception):
    """A numerical failure (a run's, or a frozen analysis's)."""

    kind: str
    """The summary's error.kind: eigen_solve, non_finite, mass_not_positive_definite,
    step_size_underflow, state_norm, integrator, tracking_stopped; model_state, flight."""
    t_s: float
    mach: float
    speed_m_s: Optional[float]
    accel_m_s2: Optional[float]
    fuel_kg_m: Optional[List[float]]
    result: "RunResult"

class Scenario:
    """A loaded, validated scenario (immutable). Pickles self-contained (vehicle and tables inline)."""

    @staticmethod
    def load(path: Union[str, PathLike]) -> "Scenario": ...
    @staticmethod
    def from_text(text: str, base_dir: Optional[Union[str, PathLike]] = None, name: str = "scenario") -> "Scenario": ...
    def with_values(self, values: Mapping[str, float]) -> "Scenario":
        """A copy with values at key paths (`flight.accel_m_s2`, `vehicle.segment[2].section.wall_m`)."""
    def self_contained_text(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def modes(self) -> int: ...
    @property
    def t_end_s(self) -> float: ...

class Model:
    """A structural model built once; modes() and matrices() at many flight states reuse it."""

    def __init__(
        self, scenario_or_vehicle: Union[Scenario, str, PathLike, None] = None, modes: Optional[int] = None, basis: Optional[str] = None
    ) -> None:
        """A scenario's model, a vehicle file's (paper model switches), or the default vehicle's (None)."""
    def modes(
        self,
        mach: Optional[float] = None,
        speed_m_s: Optional[float] = None,
        accel_m_s2: float = 0.0,
        fuel_kg_m: Optional[float] = None,
        thermal_mach: Optional[float] = None,
        speed_of_sound_m_s: float = 340.0,
    ) -> Dict[str, Any]:
        """Arrays by tracked mode: mode, kind, diagonal_hz, undamped_hz, frequency_hz,
        growth_rate_1_s, damping_ratio; k_diagonal, m_diagonal; divergent, speed_m_s."""
    def matrices(
        self,
        mach: Optional[float] = None,
        speed_m_s: Optional[float] = None,
        accel_m_s2: float = 0.0,
        fuel_kg_m: Optional[float] = None,
        thermal_mach: Optional[float] = None,
        speed_of_sound_m_s: float = 340.0,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """M, C, K (n x n)."""
    @property
    def dof(self) -> int: ...

class RunResult:
    summary: Dict[str, Any]
    t: npt.NDArray[np.float64]
    g: npt.NDArray[np.float64]
    G: Optional[npt.NDArray[np.float64]]
    mach: npt.NDArray[np.float64]
    modes_t: npt.NDArray[np.float64]
    frequency_hz: npt.NDArray[np.float64]
    growth_rate_1_s: npt.NDArray[np.float64]
    events: List[Dict[str, Any]]

def modes(
    scenario_or_vehicle: Union[Scenario, str, PathLike, None] = None,
    *,
    mach: Optional[float] = None,
    speed_m_s: Optional[float] = None,
    accel_m_s2: float = 0.0,
    fuel_kg_m: Optional[float] = None,
    thermal_mach: Optional[float] = None,
    modes: Optional[int] = None,
    basis: Optional[str] = None,
    speed_of_sound_m_s: float = 340.0,
) -> Dict[str, Any]: ...
def matrices(
    scenario_or_vehicle: Union[Scenario, str, PathLike, None] = None,
    *,
    mach: Optional[float] = None,
    speed_m_s: Optional[float] = None,
    accel_m_s2: float = 0.0,
    fuel_kg_m: Optional[float] = None,
    thermal_mach: Optional[float] = None,
    modes: Optional[int] = None,
    basis: Optional[str] = None,
    speed_of_sound_m_s: float = 340.0,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def run(scenario: Scenario, *, until_s: Optional[float] = None, integrator: Optional[str] = None, every: int = 1) -> RunResult:
    """Time-domain run without recordings. Releases the GIL; Ctrl-C raises KeyboardInterrupt;
    a numerical failure raises NumericalError."""
