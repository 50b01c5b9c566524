"""hyperbeam from Python: scenarios, frozen-time modes and time-domain runs with numpy arrays.

The compiled module `_native` holds the classes and `run`; the module-level `modes` and
`matrices` are written here, in Python, so that their keywords are parameters once and their
defaults come from the crates' constants (a Rust function cannot take a struct of keywords).
"""

from ._native import (
    DEFAULT_SPEED_OF_SOUND_M_S,
    Model,
    NumericalError,
    RunResult,
    Scenario,
    ScenarioError,
    __version__,
    _cached_model,
    _scenario_from_state,
    run,
)

__all__ = [
    "DEFAULT_SPEED_OF_SOUND_M_S",
    "Model",
    "NumericalError",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "matrices",
    "modes",
    "run",
]


def modes(
    scenario_or_vehicle=None,
    *,
    mach=None,
    speed_m_s=None,
    accel_m_s2=0.0,
    fuel_kg_m=None,
    thermal_mach=None,
    modes=None,
    basis=None,
    speed_of_sound_m_s=DEFAULT_SPEED_OF_SOUND_M_S,
):
    """Frozen-time modes of a scenario, a vehicle file or the default vehicle (None) at one
    flight state, on a cached model: `Model(scenario_or_vehicle, modes, basis).modes(...)`."""
    return _cached_model(scenario_or_vehicle, modes, basis).modes(
        mach=mach,
        speed_m_s=speed_m_s,
        accel_m_s2=accel_m_s2,
        fuel_kg_m=fuel_kg_m,
        thermal_mach=thermal_mach,
        speed_of_sound_m_s=speed_of_sound_m_s,
    )


def matrices(
    scenario_or_vehicle=None,
    *,
    mach=None,
    speed_m_s=None,
    accel_m_s2=0.0,
    fuel_kg_m=None,
    thermal_mach=None,
    modes=None,
    basis=None,
    speed_of_sound_m_s=DEFAULT_SPEED_OF_SOUND_M_S,
):
    """M, C, K of a scenario, a vehicle file or the default vehicle (None) at one flight state,
    on a cached model: `Model(scenario_or_vehicle, modes, basis).matrices(...)`."""
    return _cached_model(scenario_or_vehicle, modes, basis).matrices(
        mach=mach,
        speed_m_s=speed_m_s,
        accel_m_s2=accel_m_s2,
        fuel_kg_m=fuel_kg_m,
        thermal_mach=thermal_mach,
        speed_of_sound_m_s=speed_of_sound_m_s,
    )
