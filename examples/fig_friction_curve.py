"""The friction-velocity curve of Eq. (19) with the printed and the text-consistent values (cf. Fig. 9).

Eq. (19): mu(V) = |1 - exp(-beta2 V)| (mu_k + (mu_s - mu_k) exp(-beta1 V)), mu_s = 0.5, mu_k = 0.3.

* printed values (Sec. 3): beta1 = 20, beta2 = 1 s/m;
* text-consistent values: beta1 = 1, beta2 = 20 s/m (beta2 "describing a creep region", a steep rise
  near zero slip, then a negative slope at the disc's sliding speeds).

The figure shows mu(V) and d mu/dV for both, shades the sliding speeds r Omega of the contact
(r_i .. r_o at Omega = 5 rad/s), the creep (positive-slope, "stick" in the smoothing sense of Fig. 9)
and the negative-slope regions, and marks the creep peak v_stick.

Run:  python examples/fig_friction_curve.py [outdir]
"""
from __future__ import annotations

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from brakesqueal.friction import friction_coefficient, friction_curve_extremum, friction_slope  # noqa: E402
from brakesqueal.params import BrakeParams, FrictionParams  # noqa: E402

OMEGA = 5.0


def curve_summary(omega=OMEGA):
    """For each reading: creep-peak speed (m/s), mu range and slope range over the sliding speeds."""
    pads = BrakeParams().pads
    V = np.linspace(pads.r_i * omega, pads.r_o * omega, 201)
    out = {}
    for name, fr in (("printed", FrictionParams.paper_curve()), ("text", FrictionParams.text_curve())):
        ext = friction_curve_extremum(fr, v_max=50.0)
        s = friction_slope(fr, V)
        out[name] = {"beta1": fr.beta1, "beta2": fr.beta2, "has_negative_slope": ext["has_negative_slope"],
                     "v_peak": ext["v_peak"] if ext["has_negative_slope"] else float("nan"),
                     "mu_peak": ext["mu_peak"], "mu_sliding": (float(friction_coefficient(fr, V).min()),
                                                              float(friction_coefficient(fr, V).max())),
                     "slope_sliding": (float(s.min()), float(s.max()))}
    return out


def main(outdir="out/figures", quick=False, omega=OMEGA):
    """Write ``friction_curve.png``; returns the list of paths. ``quick`` is accepted for uniformity."""
    os.makedirs(outdir, exist_ok=True)
    pads = BrakeParams().pads
    v_lo, v_hi = pads.r_i * omega, pads.r_o * omega
    V = np.linspace(1e-4, 1.5, 1500 if not quick else 400)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    summ = curve_summary(omega)
    for col, (name, fr, title) in enumerate((
            ("printed", FrictionParams.paper_curve(), r"printed: $\beta_1$ = 20, $\beta_2$ = 1 s/m"),
            ("text", FrictionParams.text_curve(), r"text-consistent: $\beta_1$ = 1, $\beta_2$ = 20 s/m"))):
        mu = friction_coefficient(fr, V)
        s = friction_slope(fr, V)
        ax, axs = axes[0, col], axes[1, col]
        for a in (ax, axs):
            a.axvspan(v_lo, v_hi, color="tab:orange", alpha=0.18, lw=0,
                      label=rf"sliding speeds $r\Omega$, $\Omega$ = {omega:g} rad/s")
            pos = s > 0
            # shade creep (positive slope) and negative-slope speed ranges along the bottom
            a.fill_between(V, 0, 1, where=pos, transform=a.get_xaxis_transform(), color="tab:green", alpha=0.08,
                           lw=0, label=r"creep / stick: $d\mu/dV > 0$")
            a.fill_between(V, 0, 1, where=~pos, transform=a.get_xaxis_transform(), color="tab:red", alpha=0.08,
                           lw=0, label=r"negative slope: $d\mu/dV < 0$")
        ax.plot(V, mu, "k", lw=1.8)
        axs.plot(V, s, "k", lw=1.8)
        axs.axhline(0, color="0.4", lw=0.8)
        info = summ[name]
        if info["has_negative_slope"]:
            ax.axvline(info["v_peak"], color="tab:green", ls="--", lw=1)
            ax.annotate(rf"$v_{{stick}}$ = {info['v_peak']:.3f} m/s", (info["v_peak"], info["mu_peak"]),
                        xytext=(info["v_peak"] + 0.1, info["mu_peak"] + 0.03), fontsize=9,
                        arrowprops=dict(arrowstyle="->", lw=0.8))
        else:
            ax.text(0.5, 0.08, "no negative-slope branch:\nmu rises monotonically (creep everywhere)",
                    transform=ax.transAxes, ha="center", fontsize=9, color="tab:red")
        ax.text(0.98, 0.95, rf"$\mu$ over $r\Omega$: {info['mu_sliding'][0]:.3f} .. {info['mu_sliding'][1]:.3f}"
                + "\n" + rf"$d\mu/dV$: {info['slope_sliding'][0]:.3f} .. {info['slope_sliding'][1]:.3f} s/m",
                transform=ax.transAxes, ha="right", va="top", fontsize=8.5,
                bbox=dict(fc="white", ec="0.7", alpha=0.9))
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(r"$\mu$")
        ax.set_ylim(0, 0.55)
        axs.set_ylabel(r"$d\mu/dV_{slip}$ (s/m)")
        axs.set_xlabel(r"slip speed $V_{slip}$ (m/s)")
        axs.set_ylim(-0.6, 1.0 if name == "printed" else 3.0)
        if col == 0:
            ax.legend(loc="center right", fontsize=8)
    fig.suptitle(r"Eq. (19), $\mu_s$ = 0.5, $\mu_k$ = 0.3 (cf. Fig. 9: creep branch near zero slip = stick)",
                 fontsize=11)
    fig.tight_layout()
    path = os.path.join(outdir, "friction_curve.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


if __name__ == "__main__":
    for name, info in curve_summary().items():
        print(name, info)
    print(main(*(sys.argv[1:2] or ["out/figures"])))
