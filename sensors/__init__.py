"""The inertial unit: MEMS and navigation-grade accelerometers and gyros after the journal's
calibration article (Kuznetsov, Galkin, Kondratyev, Vorobyev; Trudy MIEA 27, 2019). Beside it
the rest of what an aircraft measures and the estimator's parts (docs/NAVIGATION.md):
`pitot_static`, `satellite`, `kalman_channel`, `air_wind`.

Pure numpy/scipy, the bottom layer: it imports nothing from the project's other packages; the
physics feeds it arrays (true specific force and body rates, temperature) and reads back the
measured ones. See docs/SENSORS.md.
"""

from sensors.attitude import AttitudeIntegrator, level_attitude, levelled_quaternion
from sensors.calibrated_unit import CalibratedUnit, calibrated_unit
from sensors.calibration import CalibrationSettings, CalibrationTable, run_calibration
from sensors.drift_compensation import DriftCompensator, DriftSettings, drift_settings
from sensors.grades import (
    ADXL326,
    GRADES,
    HG9900,
    IDEAL,
    MS9010,
    AccelFigures,
    Grade,
    GyroFigures,
    grade,
)
from sensors.interpolation import METHODS, Method, interpolate
from sensors.power_up import PowerUpEstimator, PowerUpZeros, gravity_body, power_up_zeros
from sensors.runway_axes import body_to_runway_matrix, load_factor_along, specific_force_runway
from sensors.unit import StrapdownUnit
from sensors.unit_errors import G0_MPS2, UnitErrors, draw_unit_errors

__all__ = [
    "ADXL326",
    "G0_MPS2",
    "GRADES",
    "HG9900",
    "IDEAL",
    "METHODS",
    "MS9010",
    "AccelFigures",
    "AttitudeIntegrator",
    "CalibratedUnit",
    "CalibrationSettings",
    "CalibrationTable",
    "DriftCompensator",
    "DriftSettings",
    "Grade",
    "GyroFigures",
    "Method",
    "PowerUpEstimator",
    "PowerUpZeros",
    "StrapdownUnit",
    "UnitErrors",
    "body_to_runway_matrix",
    "calibrated_unit",
    "draw_unit_errors",
    "drift_settings",
    "grade",
    "gravity_body",
    "interpolate",
    "level_attitude",
    "levelled_quaternion",
    "load_factor_along",
    "power_up_zeros",
    "run_calibration",
    "specific_force_runway",
]
