"""The aircraft's specific total energy, E = h + V^2/(2g) (an energy height, m; METHOD.md 1).

Pure formulas for floats and numpy arrays alike: V is the true airspeed (or the speed
relative to the air mass), h the CG height above its height at rest.
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from dynamics.units import G0_MPS2

F = TypeVar("F", float, NDArray[np.float64])


def energy_height_m(h_m: F, v_tas_mps: F) -> F:
    """Specific total energy E = h + V^2/(2g), m."""
    return h_m + v_tas_mps * v_tas_mps / (2.0 * G0_MPS2)


def required_energy_m(h_obs_m: float, v2_tas_mps: float) -> float:
    """Energy needed over the obstacle: E_req = H_obs + V2^2/(2g), m."""
    return h_obs_m + v2_tas_mps * v2_tas_mps / (2.0 * G0_MPS2)
