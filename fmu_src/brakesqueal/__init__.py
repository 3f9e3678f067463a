"""brakesqueal: one-doublet disc-brake squeal model of Kang, Krousgrill & Sadeghi (2009).

Pure physics, no FMI imports.  Units are SI throughout (m, kg, s, rad, Pa, N).
"""
from .params import (BrakeParams, DiscParams, FrictionParams, PadParams, FRICTION_CONSTANT,
                     FRICTION_CURVE, check_range)
from .modes import BesselMode, plate_mode, ritz_modes, frequency_parameter
from .friction import friction_coefficient, friction_slope, friction_curve_extremum
from .linear import (LinearCoefficients, linear_coefficients, linear_matrices, state_matrix,
                     eigensolution, merge_discriminant, merge_mu, sector_integrals, stability)

__version__ = "0.1.0"
