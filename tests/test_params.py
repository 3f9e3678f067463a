"""Parameter validation: bad values raise ValueError naming the parameter."""
import math
import re

import pytest

from brakesqueal.params import BrakeParams, DiscParams, FrictionParams, PadParams


def names(msg, name):
    return re.search(rf"(^|[^A-Za-z_]){re.escape(name)}([^A-Za-z_0-9]|$)", msg) is not None


@pytest.mark.parametrize("cls, kw, name", [
    (DiscParams, {"h": -0.013}, "h"),
    (DiscParams, {"h": 0.0}, "h"),
    (DiscParams, {"a_i": -0.01}, "a_i"),
    (DiscParams, {"a_o": 0.08}, "a_o"),           # a_o < a_i
    (DiscParams, {"rho": 0.0}, "rho"),
    (DiscParams, {"E": -1.0}, "E"),
    (DiscParams, {"nu": 0.5}, "nu"),
    (DiscParams, {"nu": float("nan")}, "nu"),
    (PadParams, {"r_o": 0.09}, "r_o"),            # r_o < r_i
    (PadParams, {"theta_c": 0.0}, "theta_c"),
    (PadParams, {"theta_c": 2 * math.pi}, "theta_c"),
    (PadParams, {"theta_c": -0.5}, "theta_c"),
    (PadParams, {"theta_c": 7.0}, "theta_c"),
    (PadParams, {"k_c": -1.0}, "k_c"),
    (PadParams, {"p_o": -1.0}, "p_o"),
    (FrictionParams, {"mu": -0.1}, "mu"),
    (FrictionParams, {"mu": 2.5}, "mu"),
    (FrictionParams, {"mu_s": 3.0}, "mu_s"),
    (FrictionParams, {"beta2": 0.0}, "beta2"),
    (FrictionParams, {"law": 2}, "friction_law"),
    (BrakeParams, {"n": 0}, "n"),
    (BrakeParams, {"n": 2.5}, "n"),
    (BrakeParams, {"zeta": -1e-3}, "zeta"),
    (BrakeParams, {"pads": PadParams(r_i=0.10, r_o=0.16)}, "r_o"),   # r_o > a_o
    (BrakeParams, {"pads": PadParams(r_i=0.05, r_o=0.14)}, "r_i"),   # r_i < a_i
])
def test_invalid_parameter_raises_naming_it(cls, kw, name):
    with pytest.raises(ValueError) as e:
        cls(**kw)
    assert names(str(e.value), name), str(e.value)


def test_thickness_larger_than_annulus_width_rejected():
    with pytest.raises(ValueError) as e:
        DiscParams(h=0.07)
    assert names(str(e.value), "h")


def test_updated_validates_and_rejects_unknown_names():
    p = BrakeParams()
    with pytest.raises(ValueError) as e:
        p.updated(h=-1.0)
    assert names(str(e.value), "h")
    with pytest.raises(ValueError) as e:
        p.updated(thickness=0.01)
    assert "thickness" in str(e.value)
    assert p.updated(mu=0.3).friction.mu == 0.3 and p.friction.mu == 0.5  # copy, frozen


def test_table1_defaults_and_pre_stress():
    p = BrakeParams()
    d, pad = p.disc, p.pads
    assert (d.a_o, d.a_i, d.h, pad.r_o, pad.r_i) == (0.150, 0.090, 0.013, 0.142, 0.100)
    assert math.isclose(math.degrees(pad.theta_c), 62.0) and pad.k_c == 0.35e11
    # p_o = N_o / A_c, A_c = theta_c (r_o^2 - r_i^2) / 2, N_o = 2000 N
    assert math.isclose(pad.p_o * 0.5 * pad.theta_c * (pad.r_o**2 - pad.r_i**2), 2000.0, rel_tol=1e-12)
    assert (d.rho, d.E, d.nu) == (7150.0, 88.9e9, 0.285)
    assert p.n == 7 and p.zeta == 2e-3
