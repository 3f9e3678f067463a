"""Radial mode shape of the n = 7 disc mode: Bessel solution versus Rayleigh-Ritz.

(a) R_7, R_7' and R_7'' (mass-normalised, rho h pi int R^2 r dr = 1) from the
Bessel frequency equation (lines) and the independent clamped-Legendre Ritz
solution (markers); (b) the cos 7 theta mode over the annulus with the pad
sector; (c) lambda^2 = omega a_o^2 sqrt(rho h / D) versus n for both methods.

Run:  python examples/fig_modes.py [outdir]
"""
from __future__ import annotations

import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from brakesqueal.modes import frequency_parameter, plate_mode, ritz_modes  # noqa: E402
from brakesqueal.params import BrakeParams  # noqa: E402


def main(outdir="out/figures", n=7, ns=tuple(range(0, 11))):
    """Write ``fig_modes.png`` in ``outdir``; return the list of PNG paths."""
    os.makedirs(outdir, exist_ok=True)
    p = BrakeParams()
    d, pad = p.disc, p.pads
    mode = plate_mode(d, n)
    om_r, shapes = ritz_modes(d, n)
    r = np.linspace(d.a_i, d.a_o, 200)
    rm = np.linspace(d.a_i, d.a_o, 17)
    fig = plt.figure(figsize=(13, 4.6), constrained_layout=True)
    ax = fig.add_subplot(1, 3, 1)
    Rr = shapes(rm, 0)
    scale = (1.0, 1e-2, 1e-4)
    for o, (c, lab) in enumerate(zip(("k", "tab:blue", "tab:red"), ("R", "R' x 1e-2 m", "R'' x 1e-4 m^2"))):
        ax.plot(r * 1e3, mode.R(r, o) * scale[o], color=c, label=f"Bessel {lab}")
        ax.plot(rm * 1e3, Rr[o] * scale[o], "o", mfc="none", color=c, ms=5)
    err = max(np.abs(shapes(r, 0)[o] - mode.R(r, o)).max() / np.abs(mode.R(r, o)).max() for o in range(3))
    ax.axvspan(pad.r_i * 1e3, pad.r_o * 1e3, color="0.9", zorder=0, label="pad r_i..r_o")
    ax.set_xlabel("r (mm)")
    ax.set_ylabel("kg$^{-1/2}$ m$^{-k}$")
    ax.set_title(f"(a) n = {n}: f = {mode.f_hz:.2f} Hz (Bessel), Ritz rel. diff "
                 f"{abs(om_r[0] - mode.omega) / mode.omega:.1e}\nshapes max rel. diff {err:.1e} (o: Ritz)",
                 fontsize=9)
    ax.legend(fontsize=7)

    ax = fig.add_subplot(1, 3, 2, projection="polar")
    th = np.linspace(-math.pi, math.pi, 361)
    TH, RR = np.meshgrid(th, r[::5])
    W = mode.R(RR.ravel()).reshape(RR.shape) * np.cos(n * TH)
    ax.pcolormesh(TH, RR, W, cmap="RdBu_r", shading="auto", rasterized=True)
    tp = np.linspace(-pad.theta_c / 2, pad.theta_c / 2, 50)
    ax.plot(np.r_[tp, tp[::-1], tp[0]], np.r_[np.full(50, pad.r_o), np.full(50, pad.r_i), pad.r_o], "k", lw=1)
    ax.set_ylim(0, d.a_o)
    ax.set_yticks([])
    ax.set_title(f"(b) R$_{n}$(r) cos {n}$\\theta$ and pad sector", fontsize=9)

    ax = fig.add_subplot(1, 3, 3)
    lb = [frequency_parameter(d, plate_mode(d, k).omega) for k in ns]
    lr = [frequency_parameter(d, ritz_modes(d, k, n_modes=1)[0][0]) for k in ns]
    ax.plot(ns, lb, "k-", label="Bessel")
    ax.plot(ns, lr, "o", mfc="none", color="tab:red", label="Ritz")
    ax.set_xlabel("nodal diameters n")
    ax.set_ylabel("$\\lambda^2 = \\omega a_o^2 \\sqrt{\\rho h / D}$")
    ax.set_title(f"(c) b/a = {d.a_i / d.a_o:.2f}, $\\nu$ = {d.nu}", fontsize=9)
    ax.legend(fontsize=8)
    path = os.path.join(outdir, "fig_modes.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


if __name__ == "__main__":
    for f in main(*sys.argv[1:2]):
        print(f)
