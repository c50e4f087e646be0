"""Unit conversions and physical constants. SI inside the stand; these are the edges."""

G0_MPS2 = 9.80665
"""Standard gravity, m/s^2."""
FT_M = 0.3048
"""One foot in metres."""
LB_KG = 0.45359237
"""One pound (mass) in kilograms."""
LBF_N = 4.4482216152605
"""One pound-force in newtons."""
KT_MPS = 1852.0 / 3600.0
"""One knot in m/s."""
KMH_MPS = 1.0 / 3.6
"""One km/h in m/s."""
IN_M = 0.0254
"""One inch in metres."""
SLUGFT3_KGM3 = 515.378818
"""One slug/ft^3 in kg/m^3."""
PSF_PA = 47.88025898
"""One lbf/ft^2 in pascals."""
HPA_PA = 100.0
"""One hectopascal in pascals."""
