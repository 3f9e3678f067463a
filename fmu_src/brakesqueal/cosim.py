"""Co-simulation of a braking stop: DiscBrake.fmu + Vehicle.fmu over fmpy.

System::

    p_o(t) ──► DiscBrake ── brake_torque (N m) ──► Vehicle
                  ▲                                   │
                  └──────────── Omega (rad/s) ◄───────┘

* :func:`run_stop` is a fixed-step master over ``fmpy.fmi2.FMU2Slave``:
  Gauss-Seidel (default; brake first, then the vehicle with the torque of the
  step just taken) or Jacobi (both with the outputs of the last communication
  point).  Every output of both FMUs is recorded at every communication point.
* :func:`write_ssp` writes the same system as an SSP 1.0 package (.ssp zip
  with SystemStructure.ssd, both FMUs under resources/, connections, units
  on the connectors, parameter values); :func:`run_ssp` runs it with
  ``fmpy.ssp.simulate_ssp``.
* :func:`squeal_analysis`, :meth:`StopResult.summary` and the writers of
  :class:`StopResult` (CSV, PNG, WAV) post-process a run.

fmpy, lxml and matplotlib are imported lazily inside the functions, so
``import brakesqueal`` works without them.  See docs/cosim.md for the
coupling, the default (squealing) stop and the energy balance.  SI units
throughout.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import sys
import time as _time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .params import BrakeParams, check_range
from .pressure import RampHold, as_profile, P_TABLE1
from .vehicle import VehicleParams

__all__ = [
    "DEFAULT_STEP", "DEFAULT_BRAKE", "DEFAULT_SEED", "SQUEAL_THRESHOLD", "WAV_RATE",
    "CosimError", "StopResult", "run_stop", "squeal_analysis", "energy_balance",
    "find_fmus", "write_ssp", "run_ssp", "ssp_parameter_set", "default_pressure", "add_stop_parser",
]

#: communication step, s: one WAV sample at 44.1 kHz (>= 6.5 samples per squeal period at 6.76 kHz)
DEFAULT_STEP = 1.0 / 44100.0
#: sample rate of the WAV written by :meth:`StopResult.write_wav`, Hz
WAV_RATE = 44100
#: seed of the doublet a1(0), m kg^1/2 (growth from here takes ~0.1 s at 50 1/s)
DEFAULT_SEED = 1e-6
#: squeal threshold on the modal amplitude envelope E(t), m kg^1/2 (docs/cosim.md)
SQUEAL_THRESHOLD = 1e-5
#: DiscBrake parameters of the default (squealing) stop: nonlinear contact model, the friction
#: curve of Eq. (19) read as in the paper's text (beta1 = 1, beta2 = 20 s/m), no modal damping
#: (the paper's limit-cycle runs, Figs 8 and 10, use zeta_n = 0); Table-1 disc and pads.
DEFAULT_BRAKE = {"nonlinear": True, "friction_law": 1, "mu_s": 0.5, "mu_k": 0.3, "beta1": 1.0,
                 "beta2": 20.0, "zeta": 0.0, "a1_start": DEFAULT_SEED}
#: default ramp time of the pressure command, s
DEFAULT_RAMP = 0.02

BRAKE_FMU = "DiscBrake.fmu"
VEHICLE_FMU = "Vehicle.fmu"


class CosimError(RuntimeError):
    """A co-simulation failed (an FMU returned an error, or the set-up is invalid)."""


def default_pressure(p_hold=P_TABLE1, t_ramp=DEFAULT_RAMP):
    """Ramp-and-hold command of the default stop: 0 -> p_hold (Pa) in t_ramp (s)."""
    return RampHold(p_hold=p_hold, t_ramp=t_ramp)


# =============================================================================
# FMUs: locate / build
# =============================================================================
def _repo_root():
    """The source checkout containing build_fmu.py, or None (installed package)."""
    here = Path(__file__).resolve().parent          # .../fmu_src/brakesqueal
    root = here.parent.parent
    return root if (root / "build_fmu.py").is_file() else None


def _source_digest(root):
    """Hash of every file that goes into the FMUs (for the cache key)."""
    h = hashlib.sha256()
    files = sorted((root / "fmu_src").glob("*.py")) + sorted((root / "fmu_src" / "brakesqueal").glob("*.py"))
    files += [root / "build_fmu.py"] + sorted((root / "fmu_src").glob("*.c"))
    for f in files:
        if f.is_file():
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _fresh(fmu_paths, root):
    """True if all FMUs exist and are newer than every source file."""
    if not all(p.is_file() for p in fmu_paths):
        return False
    t_fmu = min(p.stat().st_mtime for p in fmu_paths)
    srcs = list((root / "fmu_src").rglob("*.py")) + [root / "build_fmu.py"] + list((root / "fmu_src").glob("*.c"))
    return all(s.stat().st_mtime <= t_fmu for s in srcs if s.is_file() and "egg-info" not in str(s))


def find_fmus(fmu_dir=None, build=True, log=None):
    """Locate (and if needed build) DiscBrake.fmu and Vehicle.fmu.

    Search order:

    1. ``fmu_dir`` if given (built there with ``build_fmu.build`` if missing);
    2. ``$BRAKESQUEAL_FMU_DIR`` likewise;
    3. ``<repo>/dist`` if both FMUs are there and newer than every source file
       (what ``make fmu`` / ``make demo`` produce);
    4. a cache ``$XDG_CACHE_HOME/brakesqueal/fmu-<hash of the sources>``
       (default ``~/.cache/...``), built on first use.

    Building needs the source checkout (``build_fmu.py`` next to
    ``fmu_src/``): the package finds it relative to its own location.  An
    installed (non-editable) package cannot build and needs ``fmu_dir``.

    Returns
    -------
    (Path, Path)
        DiscBrake.fmu and Vehicle.fmu.
    """
    say = log or (lambda m: None)
    root = _repo_root()

    def _build(dest):
        if root is None:
            raise CosimError(f"{BRAKE_FMU}/{VEHICLE_FMU} not found in {dest} and build_fmu.py is not available "
                             "(installed package): build them with 'python build_fmu.py --dest DIR' in a "
                             "checkout and pass --fmu-dir DIR")
        import importlib.util
        import sys
        name = "_brakesqueal_build_fmu"
        mod = sys.modules.get(name)
        if mod is None:
            spec = importlib.util.spec_from_file_location(name, root / "build_fmu.py")
            mod = importlib.util.module_from_spec(spec)
            sys.modules[name] = mod  # dataclasses look their module up in sys.modules
            try:
                spec.loader.exec_module(mod)
            except BaseException:
                sys.modules.pop(name, None)
                raise
        say(f"building FMUs into {dest} ...")
        t0 = _time.time()
        # build next to the destination and move the files in: a concurrent run never sees half an FMU
        tmp = dest.parent / f".{dest.name}.build-{os.getpid()}"
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            built = mod.build(tmp)
            dest.mkdir(parents=True, exist_ok=True)
            for f in tmp.iterdir():
                os.replace(f, dest / f.name)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        say(f"built {', '.join(sorted(Path(p).name for p in built.values()))} in {_time.time() - t0:.1f} s")

    explicit = fmu_dir or os.environ.get("BRAKESQUEAL_FMU_DIR")
    if explicit:
        d = Path(explicit)
        paths = (d / BRAKE_FMU, d / VEHICLE_FMU)
        if not all(p.is_file() for p in paths):
            if not build:
                raise CosimError(f"{BRAKE_FMU} and {VEHICLE_FMU} not found in {d}")
            _build(d)
        return paths
    if root is not None:
        dist = root / "dist"
        paths = (dist / BRAKE_FMU, dist / VEHICLE_FMU)
        if _fresh(paths, root):
            return paths
        cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "brakesqueal" / \
            f"fmu-{_source_digest(root)}"
        paths = (cache / BRAKE_FMU, cache / VEHICLE_FMU)
        if not all(p.is_file() for p in paths):
            if not build:
                raise CosimError(f"FMUs not built (looked in {dist} and {cache})")
            _build(cache)
        return paths
    raise CosimError("no FMU directory given and no source checkout to build from: pass fmu_dir "
                     "(--fmu-dir) or set BRAKESQUEAL_FMU_DIR")


# =============================================================================
# fmpy instances
# =============================================================================
#: FMU file (path, mtime, size) -> extraction directory, reused for the whole process
_EXTRACTED = {}
#: extra handles on the FMU binaries: they stay loaded for the process lifetime
_PINNED = []


def _cleanup_extracted():
    for d in _EXTRACTED.values():
        shutil.rmtree(d, ignore_errors=True)
    _EXTRACTED.clear()


def _unzipped(path, model_identifier):
    """Extract an FMU once per process and keep its binary loaded.

    fmpy unloads an FMU's library in ``freeInstance``; every extraction to a new
    directory loads a fresh copy of the shim and of pythonfmu's library (which is
    never unloaded).  Reusing one extraction and pinning the binary keeps one copy
    per FMU file however many runs a process makes (faster, and it avoids the
    load/unload churn of dozens of library copies in one process).
    """
    import atexit
    import ctypes
    import tempfile

    from fmpy import extract

    p = Path(path).resolve()
    st = p.stat()
    key = (str(p), st.st_mtime_ns, st.st_size)
    d = _EXTRACTED.get(key)
    if d is None or not Path(d).is_dir():
        if not _EXTRACTED:
            atexit.register(_cleanup_extracted)
        d = extract(str(p), tempfile.mkdtemp(prefix=f"brakesqueal_{model_identifier}_"))
        _EXTRACTED[key] = d
        lib = Path(d) / "binaries" / "linux64" / f"{model_identifier}.so"
        if lib.is_file():
            try:
                _PINNED.append(ctypes.CDLL(str(lib)))
            except OSError:  # pragma: no cover - fmpy will report the problem
                pass
    return d


class _Instance:
    """One FMU2Slave with name-based access, a message log and clean-up."""

    def __init__(self, path, name, messages):
        from ctypes import byref
        from fmpy import read_model_description
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
        from fmpy import calloc, free

        self.name = name
        self.path = Path(path)
        self.md = read_model_description(str(path), validate=False)
        if self.md.coSimulation is None:
            raise CosimError(f"{path} is not a co-simulation FMU")
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages = messages

        def logger(env, instance, status, category, message):
            try:
                msg = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
            except Exception:  # noqa: BLE001
                msg = repr(message)
            messages.append((name, int(status), msg))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(byref(cb))
        except Exception:  # noqa: BLE001 - messages are then unformatted
            pass
        self._callbacks, self._logger = cb, logger        # keep alive
        self.unzipdir = _unzipped(path, self.md.coSimulation.modelIdentifier)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=cb)
        self._alive = True
        outs = [v for v in self.md.modelVariables if v.causality == "output"]
        self.out_real = [v for v in outs if v.type == "Real"]
        self.out_int = [v for v in outs if v.type in ("Integer", "Enumeration")]
        self.out_bool = [v for v in outs if v.type == "Boolean"]
        self.output_names = [v.name for v in self.out_real + self.out_int + self.out_bool]
        self._vr_real = [v.valueReference for v in self.out_real]
        self._vr_int = [v.valueReference for v in self.out_int]
        self._vr_bool = [v.valueReference for v in self.out_bool]

    def vr(self, name):
        try:
            return self.vars[name].valueReference
        except KeyError:
            raise CosimError(f"{self.path.name} has no variable {name!r}") from None

    def start_values(self, causality="parameter"):
        """Start values of the variables of a causality, converted to Python types."""
        out = {}
        for v in self.md.modelVariables:
            if v.causality == causality and v.start is not None:
                out[v.name] = _convert(v.type, v.start)
        return out

    def set(self, values):
        """Set variables by name (any type)."""
        for name, value in values.items():
            v = self.vars.get(name)
            if v is None:
                raise CosimError(f"{self.path.name} has no variable {name!r} "
                                 f"(parameters: {sorted(self.start_values())})")
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                if isinstance(value, bool) or float(value) != int(value):
                    raise CosimError(f"{name} = {value!r} must be an integer")
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setString([v.valueReference], [str(value)])

    def read_outputs(self):
        f = self.fmu
        vals = f.getReal(self._vr_real) if self._vr_real else []
        if self._vr_int:
            vals += f.getInteger(self._vr_int)
        if self._vr_bool:
            vals += [float(bool(b)) for b in f.getBoolean(self._vr_bool)]
        return vals

    def free(self):
        if not self._alive:
            return
        self._alive = False
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - best effort
            pass
        try:
            self.fmu.freeInstance()
        except Exception:  # noqa: BLE001
            pass


def _convert(typ, value):
    if typ == "Real":
        return float(value)
    if typ in ("Integer", "Enumeration"):
        return int(value)
    if typ == "Boolean":
        return value if isinstance(value, bool) else str(value).strip().lower() in ("true", "1")
    return value


# =============================================================================
# result
# =============================================================================
@dataclass
class StopResult:
    """Recorded co-simulation of a stop.

    Attributes
    ----------
    time : ndarray (m,)
        Communication points, s.
    signals : dict of name -> ndarray (m,)
        Every output of both FMUs (vehicle: v, Omega, x, decel, stopped, ...;
        brake: a1, a2, a1_dot, a2_dot, psi, wave_direction, brake_torque,
        w_probe, stick_fraction) and the pressure command ``p_o`` (Pa).
    units : dict of name -> str
    vehicle : VehicleParams
    brake : dict
        DiscBrake parameter values used (FMU start values overridden by the run).
    pressure : callable
        The p_o(t) command.
    step : float
        Communication step, s.
    ordering : str
    wall_s : float
        Wall-clock time of the run (instantiation + stepping), s.
    stopped : bool
        Whether the vehicle came to rest before ``t_max``.
    messages : list of (instance, status, message)
        FMU log messages.
    """

    time: np.ndarray
    signals: dict
    units: dict
    vehicle: VehicleParams
    brake: dict
    pressure: object
    step: float
    ordering: str
    wall_s: float
    stopped: bool
    messages: list = field(default_factory=list)
    squeal_threshold: float = SQUEAL_THRESHOLD

    def __getitem__(self, name):
        return self.signals[name]

    @property
    def names(self):
        return list(self.signals)

    # -- derived --------------------------------------------------------------------------
    @property
    def brake_params(self):
        """BrakeParams of the run (for the squeal frequency / mode shape)."""
        flat = BrakeParams().flat()
        kw = {k: self.brake[k] for k in flat if k in self.brake and k != "p_o"}
        return BrakeParams().updated(**kw)

    def squeal_omega(self):
        """Angular frequency (rad/s) of the least stable root of Eq. (36) at the held p_o and v0/R_w."""
        from .linear import stability
        p_hold = float(getattr(self.pressure, "p_hold", np.max(self.signals["p_o"])))
        bp = self.brake_params.updated(p_o=p_hold)
        st = stability(bp, self.vehicle.v0 / self.vehicle.wheel_radius)
        return 2 * math.pi * st["squeal_frequency_hz"]

    @property
    def stop_index(self):
        """Index of the first communication point at rest (or the last one)."""
        st = self.signals.get("stopped")
        if st is not None and np.any(st > 0.5):
            return int(np.argmax(st > 0.5))
        return len(self.time) - 1

    @property
    def stop_time(self):
        """First communication point at which the vehicle is at rest, s (within one step), or NaN."""
        return float(self.time[self.stop_index]) if self.stopped else math.nan

    def squeal(self, threshold=None):
        """:func:`squeal_analysis` of this run."""
        s = self.signals
        return squeal_analysis(self.time, s["a1"], s["a2"], s["a1_dot"], s["a2_dot"], s["w_probe"],
                               omega=self.squeal_omega(),
                               threshold=self.squeal_threshold if threshold is None else threshold)

    def energy(self):
        """:func:`energy_balance` of this run."""
        return energy_balance(self.time, self.signals, self.vehicle)

    def summary(self, threshold=None):
        """JSON-ready dict of the stop (see ``brakesqueal stop --json``)."""
        e = self.energy()
        sq = self.squeal(threshold)
        vp = self.vehicle
        i = self.stop_index
        out = {
            "stop_time_s": self.stop_time,
            "stop_distance_m": float(self.signals["x"][i]),
            "stopped": bool(self.stopped),
            "kinetic_energy_J": e["kinetic_energy_J"],
            "brake_work_J": e["brake_work_J"],
            "resistance_work_J": e["resistance_work_J"],
            "grade_work_J": e["grade_work_J"],
            "hold_work_J": e["hold_work_J"],
            "energy_balance_error_rel": e["energy_balance_error_rel"],
            "brake_work_vehicle_fmu_J": e["brake_work_vehicle_fmu_J"],
            "squeal_onset_s": sq["onset_s"],
            "squeal_end_s": sq["end_s"],
            "squeal_duration_s": sq["duration_s"],
            "squeal_frequency_hz": sq["frequency_hz"],
            "squeal_threshold": sq["threshold"],
            "squeal_onset_speed_m_s": _at(self.time, self.signals["v"], sq["onset_s"]),
            "squeal_end_speed_m_s": _at(self.time, self.signals["v"], sq["end_s"]),
            "max_a_amplitude": sq["max_amplitude"],
            "max_brake_torque_Nm": float(np.max(self.signals["brake_torque"][: i + 1])),
            "mean_decel_m_s2": (vp.v0 / self.stop_time) if self.stopped and self.stop_time > 0 else None,
            "wall_s": self.wall_s,
            "sim_s_per_wall_s": float(self.time[-1] - self.time[0]) / self.wall_s if self.wall_s > 0 else None,
            "n_steps": len(self.time) - 1,
            "step_s": self.step,
            "sample_rate_hz": 1.0 / self.step,
            "ordering": self.ordering,
            "model": "nonlinear" if self.brake.get("nonlinear") else "linear",
            "vehicle": {"mass_kg": vp.mass, "wheel_radius_m": vp.wheel_radius, "n_braked": vp.n_braked,
                        "v0_m_s": vp.v0, "c_rr": vp.c_rr, "cd_a_m2": vp.cd_a, "rho_air_kg_m3": vp.rho_air,
                        "grade_rad": vp.grade, "v_stop_m_s": vp.v_stop, "hold_torque_Nm": vp.hold_torque},
            "brake": {k: self.brake[k] for k in ("nonlinear", "friction_law", "mu", "mu_s", "mu_k", "beta1",
                                                 "beta2", "zeta", "n", "a1_start") if k in self.brake},
            "pressure": self.pressure.to_dict() if hasattr(self.pressure, "to_dict") else repr(self.pressure),
        }
        return out

    # -- writers --------------------------------------------------------------------------
    def write_csv(self, path):
        """CSV with header ``time`` then the signal names (FMU variable names), SI units."""
        path = Path(path)
        names = list(self.signals)
        data = np.column_stack([self.time] + [self.signals[n] for n in names])
        np.savetxt(path, data, delimiter=",", header=",".join(["time"] + names), comments="", fmt="%.10g")
        return path

    def write_wav(self, path, rate=WAV_RATE):
        """WAV (16 bit mono, ``rate`` Hz) of the disc surface velocity dw/dt at the probe point.

        The velocity is the central difference of the recorded ``w_probe``
        (every communication point), resampled to ``rate`` with a polyphase
        filter when 1/step differs, faded in/out over 5 ms and normalised to
        -1 dBFS.  Returns a dict with the path, duration and peak velocity.
        """
        import wave
        from fractions import Fraction

        w = np.asarray(self.signals["w_probe"], dtype=float)
        if w.size < 3:
            raise CosimError("run too short for a WAV")
        vel = np.gradient(w, self.step)
        peak_velocity = float(np.max(np.abs(vel)))
        fs_in = 1.0 / self.step
        if abs(fs_in - rate) > 1e-6 * rate:
            from scipy.signal import resample_poly
            fr = Fraction(rate / fs_in).limit_denominator(2000)
            vel = resample_poly(vel, fr.numerator, fr.denominator)
        nf = min(len(vel) // 2, int(0.005 * rate))
        if nf > 0:
            ramp = 0.5 - 0.5 * np.cos(np.linspace(0, math.pi, nf))
            vel[:nf] *= ramp
            vel[-nf:] *= ramp[::-1]
        m = np.max(np.abs(vel))
        pcm = np.zeros(len(vel), dtype="<i2") if m == 0 or not np.isfinite(m) else \
            np.round(vel / m * (0.891 * 32767)).astype("<i2")
        path = Path(path)
        with wave.open(str(path), "wb") as wf:
            wf.setnchannels(1)
            wf.setsampwidth(2)
            wf.setframerate(int(rate))
            wf.writeframes(pcm.tobytes())
        return {"path": str(path), "rate_hz": int(rate), "duration_s": len(pcm) / rate,
                "peak_surface_velocity_m_s": peak_velocity}

    def write_plots(self, out_dir, threshold=None):
        """PNG figures: ``stop_vehicle.png`` (v, Omega, p_o, brake torque, decel) and
        ``stop_squeal.png`` (a1/a2, psi, envelope with the squeal threshold, instantaneous
        frequency).  Returns the list of paths."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        out_dir = Path(out_dir)
        t, s = self.time, self.signals
        sq = self.squeal(threshold)
        paths = []

        fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
        ax[0].plot(t, s["v"], "C0")
        ax[0].set_ylabel("v (m/s)", color="C0")
        a0 = ax[0].twinx()
        a0.plot(t, s["Omega"], "C1", lw=0.8, ls="--")
        a0.set_ylabel("Omega (rad/s)", color="C1")
        ax[0].set_title(f"Braking stop: v0 = {self.vehicle.v0:g} m/s, m = {self.vehicle.mass:g} kg, "
                        f"{self.vehicle.n_braked} braked wheels, R_w = {self.vehicle.wheel_radius:g} m")
        ax[1].plot(t, s["p_o"] / 1e3, "C2")
        ax[1].set_ylabel("p_o (kPa)")
        tt, lo, hi = _minmax(t, s["brake_torque"])
        ax[2].fill_between(tt, lo, hi, color="C3", lw=0.5)
        ax[2].set_ylabel("brake torque (N m)")
        ax[3].plot(t, s["decel"], "C4", lw=0.8)
        ax[3].set_ylabel("decel (m/s$^2$)")
        ax[3].set_xlabel("t (s)")
        paths.append(_save_stop_figure(plt, fig, ax, sq, out_dir / "stop_vehicle.png"))

        fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
        for name, c in (("a1", "C0"), ("a2", "C1")):
            tt, lo, hi = _minmax(t, s[name])
            ax[0].fill_between(tt, lo, hi, color=c, alpha=0.6, lw=0.3, label=name)
        ax[0].set_ylabel("a1, a2 (m kg$^{1/2}$)")
        ax[0].legend(loc="upper right")
        ax[0].set_title("Doublet response (shaded band: squeal above the threshold)")
        tt, lo, hi = _minmax(t, s["psi"])
        ax[1].fill_between(tt, lo, hi, color="C2", lw=0.3)
        ax[1].axhline(0, color="k", lw=0.5)
        ax[1].set_ylabel("psi (m$^2$ kg/s)\n> 0 forward wave")
        env = sq["envelope"]
        ax[2].semilogy(t, np.maximum(env, 1e-300), "C3", label="envelope E(t)")
        ax[2].axhline(sq["threshold"], color="k", ls="--", lw=0.8, label=f"threshold {sq['threshold']:g}")
        ax[2].set_ylim(max(np.min(env[env > 0]) if np.any(env > 0) else 1e-12, 1e-12) / 3,
                       max(np.max(env), sq["threshold"]) * 3)
        ax[2].set_ylabel("E (m kg$^{1/2}$)")
        ax[2].legend(loc="lower right")
        f_inst = sq["inst_frequency_hz"]
        ax[3].plot(t, f_inst / 1e3, "C4", lw=0.8)
        ax[3].set_ylabel("inst. frequency (kHz)")
        if np.any(np.isfinite(f_inst)):
            fm = np.nanmedian(f_inst)
            ax[3].set_ylim(fm / 1e3 - 0.2, fm / 1e3 + 0.2)
        ax[3].set_xlabel("t (s)")
        paths.append(_save_stop_figure(plt, fig, ax, sq, out_dir / "stop_squeal.png"))
        return paths

    def write_all(self, out_dir, threshold=None):
        """stop.csv, stop_vehicle.png, stop_squeal.png, stop_squeal.wav and summary.json in ``out_dir``."""
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        files = {"csv": str(self.write_csv(out_dir / "stop.csv"))}
        files["png"] = [str(p) for p in self.write_plots(out_dir, threshold)]
        files["wav"] = self.write_wav(out_dir / "stop_squeal.wav")["path"]
        summ = self.summary(threshold)
        summ["files"] = dict(files, json=str(out_dir / "summary.json"))
        from .cli import _jsonable
        (out_dir / "summary.json").write_text(json.dumps(_jsonable(summ), indent=2) + "\n")
        return summ


def _save_stop_figure(plt, fig, ax, sq, path):
    """Grid, shade the squeal interval (if any), save at 110 dpi and close; returns ``path``."""
    for a in ax:
        a.grid(alpha=0.3)
        if sq["onset_s"] is not None:
            a.axvspan(sq["onset_s"], sq["end_s"], color="orange", alpha=0.12, lw=0)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _at(t, y, t0):
    return None if t0 is None else float(np.interp(t0, t, y))


def _minmax(t, y, nbins=3000):
    """Per-bin min/max of a dense oscillatory signal (for plotting bands); keeps the last sample."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(y) <= 2 * nbins:
        return t, y, y
    edges = np.linspace(0, len(y), nbins + 1).astype(int)
    lo = np.minimum.reduceat(y, edges[:-1])
    hi = np.maximum.reduceat(y, edges[:-1])
    tt = t[edges[:-1]]
    return np.append(tt, t[-1]), np.append(lo, y[-1]), np.append(hi, y[-1])


# =============================================================================
# post-processing
# =============================================================================
def squeal_analysis(t, a1, a2, a1_dot, a2_dot, w_probe, omega, threshold=SQUEAL_THRESHOLD):
    """Squeal envelope, onset/end, dominant and instantaneous frequency.

    The envelope is the modal amplitude

        E(t) = sqrt(a1^2 + a2^2 + (a1'^2 + a2'^2) / omega^2)     (m kg^1/2),

    exact (constant) for harmonic motion at ``omega`` and independent of the
    orientation of the nodal lines; a standing wave of amplitude A gives
    E = A, a travelling wave with amplitude A in each coordinate sqrt(2) A.
    The squeal is the interval where E exceeds ``threshold``: onset is the
    first up-crossing, end the last down-crossing (both linearly
    interpolated; end = last sample if still squealing).

    Parameters
    ----------
    t : ndarray
        Times, s (uniform step).
    a1, a2, a1_dot, a2_dot : ndarray
        Modal coordinates (m kg^1/2) and rates (m kg^1/2 / s).
    w_probe : ndarray
        Transverse deflection at the probe, m.
    omega : float
        Angular frequency of the squeal mode, rad/s.
    threshold : float
        Squeal threshold on E, m kg^1/2.

    Returns
    -------
    dict
        ``envelope`` (array), ``onset_s``, ``end_s``, ``duration_s``,
        ``frequency_hz`` (spectral peak of w_probe over the squeal, or None),
        ``inst_frequency_hz`` (array; NaN outside the squeal), ``max_amplitude``,
        ``threshold``, ``squealing_at_end``.
    """
    t = np.asarray(t, dtype=float)
    env = np.sqrt(np.asarray(a1) ** 2 + np.asarray(a2) ** 2
                  + (np.asarray(a1_dot) ** 2 + np.asarray(a2_dot) ** 2) / omega ** 2)
    above = env > threshold
    res = {"envelope": env, "threshold": float(threshold), "max_amplitude": float(np.max(env)),
           "onset_s": None, "end_s": None, "duration_s": None, "frequency_hz": None,
           "squealing_at_end": bool(above[-1]), "inst_frequency_hz": np.full(t.shape, np.nan)}
    if not np.any(above):
        return res
    i0 = int(np.argmax(above))
    i1 = len(above) - 1 - int(np.argmax(above[::-1]))

    def cross(i, j):   # linear interpolation of E = threshold between samples i and j
        e0, e1 = env[i], env[j]
        return float(t[i] + (threshold - e0) * (t[j] - t[i]) / (e1 - e0)) if e1 != e0 else float(t[j])

    onset = float(t[0]) if i0 == 0 else cross(i0 - 1, i0)
    end = float(t[-1]) if i1 == len(t) - 1 else cross(i1, i1 + 1)
    res.update(onset_s=onset, end_s=end, duration_s=end - onset)
    h = float(np.median(np.diff(t)))
    w = np.asarray(w_probe, dtype=float)
    seg = w[i0:i1 + 1]
    if seg.size >= 32:
        seg = (seg - seg.mean()) * np.hanning(seg.size)
        nfft = 1 << int(math.ceil(math.log2(seg.size * 8)))
        S = np.abs(np.fft.rfft(seg, nfft))
        k = int(np.argmax(S[1:])) + 1
        if 1 <= k < len(S) - 1:
            la, lb, lc = np.log(S[k - 1:k + 2] + 1e-300)
            dk = 0.5 * (la - lc) / (la - 2 * lb + lc) if (la - 2 * lb + lc) != 0 else 0.0
        else:
            dk = 0.0
        res["frequency_hz"] = float((k + dk) / (nfft * h))
        # instantaneous frequency: phase derivative of the analytic signal, 1 ms moving average
        from scipy.signal import hilbert
        z = hilbert(w - np.mean(w[i0:i1 + 1]))
        ph = np.unwrap(np.angle(z))
        f = np.gradient(ph, h) / (2 * math.pi)
        nav = max(1, int(round(1e-3 / h)))
        f = np.convolve(f, np.ones(nav) / nav, mode="same")
        f[~above] = np.nan
        res["inst_frequency_hz"] = f
    return res


def energy_balance(t, signals, vehicle: VehicleParams):
    """Energy balance of a recorded stop (trapezoidal rule on the recorded signals).

    1/2 m v0^2 = n_braked int T_b Omega dt + int (F_roll + F_aero) v dt
                 + int m g sin(grade) v dt + W_hold + 1/2 m v_end^2

    ``W_hold`` = 1/2 m v_stop^2 is the kinetic energy taken by the holding
    brake when the stop criterion v < v_stop fires (see
    :mod:`brakesqueal.vehicle`).  Returns the terms (J), the relative error
    |lhs - rhs| / lhs and, as a cross-check, the vehicle FMU's exact
    held-input brake work ``brake_work_vehicle_fmu_J``.
    """
    t = np.asarray(t, dtype=float)
    vp = vehicle
    v, Om, T = (np.asarray(signals[k], dtype=float) for k in ("v", "Omega", "brake_torque"))
    ke0 = 0.5 * vp.mass * vp.v0 ** 2
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    w_brake = vp.n_braked * float(trap(T * Om, t))
    f_roll = np.where(v > 0.0, vp.rolling_force, 0.0)
    f_aero = 0.5 * vp.rho_air * vp.cd_a * v ** 2
    w_res = float(trap((f_roll + f_aero) * v, t))
    w_grade = vp.grade_force * float(signals["x"][-1])
    stopped = signals.get("stopped")
    w_hold = 0.0
    if stopped is not None and np.any(np.asarray(stopped) > 0.5) and vp.v_stop > 0:
        i = int(np.argmax(np.asarray(stopped) > 0.5))
        v_prev = float(v[i - 1]) if i > 0 else vp.v0
        w_hold = 0.5 * vp.mass * min(vp.v_stop, v_prev) ** 2
    ke_end = 0.5 * vp.mass * float(v[-1]) ** 2
    rhs = w_brake + w_res + w_grade + w_hold + ke_end
    err = abs(ke0 - rhs) / ke0 if ke0 > 0 else 0.0
    bw = signals.get("brake_work")
    return {"kinetic_energy_J": ke0, "brake_work_J": w_brake, "resistance_work_J": w_res,
            "grade_work_J": w_grade, "hold_work_J": w_hold, "final_kinetic_energy_J": ke_end,
            "energy_balance_error_rel": err,
            "brake_work_vehicle_fmu_J": None if bw is None else float(np.asarray(bw)[-1])}


# =============================================================================
# the master
# =============================================================================
def _progress_printer(stream=None):
    stream = stream or sys.stderr

    def show(fraction, info):
        print(f"[stop] {100 * fraction:5.1f} %  t = {info['t']:.4f} s  v = {info['v']:.3f} m/s  "
              f"wall {info['wall_s']:.1f} s", file=stream, flush=True)
    return show


def run_stop(brake_fmu=None, vehicle_fmu=None, *, vehicle=None, brake=None, pressure=None,
             step=DEFAULT_STEP, ordering="gauss-seidel", t_max=30.0, t_after_stop=0.0,
             progress=None, progress_every=0.1, initial_exchange=True, fmu_dir=None,
             squeal_threshold=SQUEAL_THRESHOLD):
    """Co-simulate a braking stop with DiscBrake.fmu and Vehicle.fmu (fmpy FMU2Slave).

    Parameters
    ----------
    brake_fmu, vehicle_fmu : path or None
        The FMUs; ``None`` = :func:`find_fmus` (``fmu_dir``, dist/, cache; built if missing).
    vehicle : VehicleParams, dict or None
        Vehicle parameters (dict: overrides of the :class:`VehicleParams` defaults).
    brake : dict or None
        DiscBrake parameter values, applied on top of :data:`DEFAULT_BRAKE`
        (e.g. ``{"nonlinear": False}`` for the linear model).
    pressure : callable, float or None
        p_o(t) command (Pa): a profile of :mod:`brakesqueal.pressure`, any
        callable of t, or a constant; default :func:`default_pressure`.
    step : float
        Communication step h, s (default 1/44100 s: the brake output is
        recorded at audio rate, so the WAV needs no resampling).
    ordering : {"gauss-seidel", "jacobi"}
        Gauss-Seidel: per step, the brake steps with (p_o(t_k), Omega(t_k)),
        then the vehicle steps with the brake torque at t_k+1.  Jacobi: both
        step with the outputs at t_k (the brake torque read after the previous
        step).
    t_max : float
        Give up after this simulated time, s.
    t_after_stop : float
        Keep simulating this long after the vehicle is at rest, s.
    progress : None, True or callable
        ``callable(fraction, info)`` is called every ``progress_every`` of
        progress (fraction = max(1 - v/v0, t/t_max); info has t, v, wall_s,
        steps); ``True`` prints to stderr.
    initial_exchange : bool
        True: after initialization the inputs are set from the other FMU's
        initial outputs (consistent start).  False: all connected inputs are
        0 during the first step, as in ``fmpy.ssp.simulate_ssp`` (used to
        show that the SSP reproduces the master exactly).
    fmu_dir : path or None
        Passed to :func:`find_fmus`.
    squeal_threshold : float
        Threshold on the envelope, m kg^1/2 (used by the result's summary).

    Returns
    -------
    StopResult
    """
    if ordering not in ("gauss-seidel", "jacobi"):
        raise ValueError(f"ordering = {ordering!r} is outside the allowed set {{'gauss-seidel', 'jacobi'}}")
    h = check_range("step", step, 0.0, 1.0, unit="s")
    t_max = check_range("t_max", t_max, 0.0, 1e6, unit="s")
    t_after_stop = check_range("t_after_stop", t_after_stop, 0.0, 1e6, lo_open=False, unit="s")
    if isinstance(vehicle, VehicleParams):
        vp = vehicle
    else:
        vp = VehicleParams().updated(**(vehicle or {}))
    P = default_pressure() if pressure is None else as_profile(pressure)
    brake_over = dict(DEFAULT_BRAKE)
    brake_over.update(brake or {})
    if brake_fmu is None or vehicle_fmu is None:
        bf, vf = find_fmus(fmu_dir)
        brake_fmu = brake_fmu or bf
        vehicle_fmu = vehicle_fmu or vf
    if progress is True:
        progress = _progress_printer()

    messages = []
    wall0 = _time.perf_counter()
    t0 = 0.0
    inst = []
    try:
        veh = _Instance(vehicle_fmu, "vehicle", messages)
        inst.append(veh)
        brk = _Instance(brake_fmu, "brake", messages)
        inst.append(brk)
        brake_values = brk.start_values()
        brake_values.update(brake_over)
        veh_values = {k: getattr(vp, k) for k in veh.start_values()}
        from fmpy.fmi1 import FMICallException
        try:
            veh.fmu.setupExperiment(startTime=t0)
            veh.set(veh_values)
            veh.fmu.enterInitializationMode()
            veh.fmu.exitInitializationMode()
            vr_om, vr_T = veh.vr("Omega"), brk.vr("brake_torque")
            Om = veh.fmu.getReal([vr_om])[0] if initial_exchange else 0.0
            brk.fmu.setupExperiment(startTime=t0)
            brk.set({k: v for k, v in brake_over.items()})
            p_now = float(P(t0))
            vr_p, vr_Om_in, vr_T_in = brk.vr("p_o"), brk.vr("Omega"), veh.vr("brake_torque")
            brk.fmu.enterInitializationMode()
            if initial_exchange:
                brk.fmu.setReal([vr_p, vr_Om_in], [p_now, Om])
            brk.fmu.exitInitializationMode()
            T = brk.fmu.getReal([vr_T])[0] if initial_exchange else 0.0
            veh.fmu.setReal([vr_T_in], [T])
            if not initial_exchange:
                brk.fmu.setReal([vr_p, vr_Om_in], [0.0, 0.0])
        except FMICallException as e:
            raise CosimError(f"initialization failed: {e}; FMU messages: {_last(messages)}") from None

        names_v, names_b = veh.output_names, brk.output_names
        iv_om, iv_stop, iv_v = names_v.index("Omega"), names_v.index("stopped"), names_v.index("v")
        ib_T = names_b.index("brake_torque")
        row = [t0] + veh.read_outputs() + brk.read_outputs() + [p_now]
        rows = [row]
        Om = row[1 + iv_om]
        T = row[1 + len(names_v) + ib_T]
        b_set, b_step, b_read = brk.fmu.setReal, brk.fmu.doStep, brk.read_outputs
        v_set, v_step, v_read = veh.fmu.setReal, veh.fmu.doStep, veh.read_outputs
        bin_vr, vin_vr = [vr_p, vr_Om_in], [vr_T_in]
        gs = ordering == "gauss-seidel"
        n_max = int(math.ceil(t_max / h - 1e-9))
        k_stop = None
        n_after = int(round(t_after_stop / h))
        next_report = progress_every
        v0 = max(vp.v0, 1e-300)
        k = 0
        try:
            for k in range(n_max):
                t = t0 + k * h
                if k == 0 and not initial_exchange:
                    p_in, om_in, T_in = 0.0, 0.0, 0.0      # fmpy.ssp: connectors start at 0
                else:
                    p_in, om_in, T_in = float(P(t)), Om, T
                if gs:
                    b_set(bin_vr, [p_in, om_in])
                    b_step(t, h)
                    bout = b_read()
                    T = bout[ib_T]
                    v_set(vin_vr, [T])
                    v_step(t, h)
                    vout = v_read()
                else:
                    b_set(bin_vr, [p_in, om_in])
                    v_set(vin_vr, [T_in])
                    b_step(t, h)
                    v_step(t, h)
                    bout = b_read()
                    vout = v_read()
                    T = bout[ib_T]
                Om = vout[iv_om]
                t_new = t0 + (k + 1) * h
                rows.append([t_new] + vout + bout + [float(P(t_new))])
                if k_stop is None and vout[iv_stop] > 0.5:
                    k_stop = k
                if k_stop is not None and k - k_stop >= n_after:
                    break
                if progress is not None:
                    frac = max(1.0 - vout[iv_v] / v0, (t_new - t0) / t_max)
                    if frac >= next_report:
                        progress(min(frac, 1.0), {"t": t_new, "v": vout[iv_v], "steps": k + 1,
                                                  "wall_s": _time.perf_counter() - wall0})
                        while next_report <= frac:
                            next_report += progress_every
        except FMICallException as e:
            raise CosimError(f"co-simulation failed at t = {t0 + k * h:.9g} s: {e}; "
                             f"FMU messages: {_last(messages)}") from None
        if progress is not None:
            progress(1.0, {"t": rows[-1][0], "v": rows[-1][1 + iv_v], "steps": len(rows) - 1,
                           "wall_s": _time.perf_counter() - wall0})
        units = {}
        for ins in (veh, brk):
            for v in ins.out_real:
                units[v.name] = _unit_of(ins, v)
        units["p_o"] = "Pa"
    finally:
        for ins in inst:
            ins.free()
    wall = _time.perf_counter() - wall0

    data = np.asarray(rows, dtype=float)
    signals = {}
    col = 1
    for n in names_v:
        signals[n] = data[:, col]
        col += 1
    for n in names_b:
        signals[n if n not in signals else f"brake.{n}"] = data[:, col]
        col += 1
    signals["p_o"] = data[:, col]
    brake_used = dict(brake_values)
    return StopResult(time=data[:, 0], signals=signals, units=units, vehicle=vp, brake=brake_used,
                      pressure=P, step=h, ordering=ordering, wall_s=wall, stopped=k_stop is not None,
                      messages=messages, squeal_threshold=squeal_threshold)


def _unit_of(ins, var):
    return getattr(var, "unit", None) or ""


def _last(messages, n=5):
    return "; ".join(f"[{m[0]}] {m[2]}" for m in messages[-n:]) or "(none)"


# =============================================================================
# SSP
# =============================================================================
_SSP_NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
#: SSP units (SI base-unit exponents)
_SSP_UNITS = {
    "Pa": {"kg": 1, "m": -1, "s": -2}, "rad/s": {"rad": 1, "s": -1}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "m/s": {"m": 1, "s": -1}, "m": {"m": 1}, "m/s2": {"m": 1, "s": -2}, "1": {}, "kg": {"kg": 1},
    "rad": {"rad": 1}, "J": {"kg": 1, "m": 2, "s": -2}, "m2": {"m": 2}, "kg/m3": {"kg": 1, "m": -3},
    "s/m": {"s": 1, "m": -1}, "N/m3": {"kg": 1, "m": -2, "s": -2}, "s": {"s": 1},
    "m2.kg/s": {"kg": 1, "m": 2, "s": -1},
}
#: connectors of the SSP system: (component, name, kind, type, unit)
SSP_CONNECTORS = (
    ("brake", "p_o", "input", "Real", "Pa"),
    ("brake", "Omega", "input", "Real", "rad/s"),
    ("brake", "brake_torque", "output", "Real", "N.m"),
    ("brake", "a1", "output", "Real", None),
    ("brake", "a2", "output", "Real", None),
    ("brake", "a1_dot", "output", "Real", None),
    ("brake", "a2_dot", "output", "Real", None),
    ("brake", "psi", "output", "Real", "m2.kg/s"),
    ("brake", "w_probe", "output", "Real", "m"),
    ("brake", "stick_fraction", "output", "Real", "1"),
    ("vehicle", "brake_torque", "input", "Real", "N.m"),
    ("vehicle", "v", "output", "Real", "m/s"),
    ("vehicle", "Omega", "output", "Real", "rad/s"),
    ("vehicle", "x", "output", "Real", "m"),
    ("vehicle", "decel", "output", "Real", "m/s2"),
    ("vehicle", "brake_work", "output", "Real", "J"),
    ("vehicle", "resistance_work", "output", "Real", "J"),
)
SSP_CONNECTIONS = (
    (None, "p_o", "brake", "p_o"),
    ("vehicle", "Omega", "brake", "Omega"),
    ("brake", "brake_torque", "vehicle", "brake_torque"),
)


def _md_units(path):
    """{variable name: unit} of an FMU's modelDescription."""
    from fmpy import read_model_description
    md = read_model_description(str(path), validate=False)
    return {v.name: (v.unit or (v.declaredType.unit if v.declaredType is not None else None))
            for v in md.modelVariables}, {v.name: v for v in md.modelVariables}


def write_ssp(path, brake_fmu=None, vehicle_fmu=None, *, vehicle=None, brake=None, step=DEFAULT_STEP,
              stop_time=1.0, fmu_dir=None):
    """Write the stop as an SSP 1.0 package that ``fmpy.ssp.simulate_ssp`` runs.

    Contents: ``SystemStructure.ssd`` (system ``BrakeStop`` with a system
    input connector ``p_o`` (Pa), components ``brake`` and ``vehicle``, the
    three connections p_o -> brake.p_o, vehicle.Omega -> brake.Omega and
    brake.brake_torque -> vehicle.brake_torque, SI units on every connector
    and in ``Units``, a system-level ParameterBinding with every parameter of
    the run as an inline ``ssv:ParameterSet``, and a DefaultExperiment) and
    both FMUs under ``resources/``.

    Note that fmpy 0.3 reads but does not apply ParameterBindings: pass
    :func:`ssp_parameter_set` to ``simulate_ssp`` (:func:`run_ssp` does).

    Parameters
    ----------
    path : path
        Output .ssp file.
    brake_fmu, vehicle_fmu : path or None
        FMUs to embed (default: :func:`find_fmus`).
    vehicle : VehicleParams, dict or None
    brake : dict or None
        As for :func:`run_stop`.
    step : float
        Communication step written as an annotation-free hint (s); fmpy takes it as an argument.
    stop_time : float
        DefaultExperiment stopTime, s.
    """
    from lxml import etree

    if brake_fmu is None or vehicle_fmu is None:
        bf, vf = find_fmus(fmu_dir)
        brake_fmu, vehicle_fmu = brake_fmu or bf, vehicle_fmu or vf
    vp = vehicle if isinstance(vehicle, VehicleParams) else VehicleParams().updated(**(vehicle or {}))
    bvals = dict(DEFAULT_BRAKE)
    bvals.update(brake or {})
    u_b, var_b = _md_units(brake_fmu)
    u_v, var_v = _md_units(vehicle_fmu)
    params = []
    for name in var_v:
        v = var_v[name]
        if v.causality == "parameter":
            params.append(("vehicle." + name, v.type, getattr(vp, name), u_v.get(name)))
    for name, value in bvals.items():
        if name not in var_b:
            raise CosimError(f"{Path(brake_fmu).name} has no parameter {name!r}")
        params.append(("brake." + name, var_b[name].type, value, u_b.get(name)))

    SSD, SSC, SSV = (f"{{{_SSP_NS[k]}}}" for k in ("ssd", "ssc", "ssv"))
    root = etree.Element(SSD + "SystemStructureDescription", nsmap=_SSP_NS, version="1.0", name="BrakeStop",
                         generationTool="brakesqueal.cosim")
    system = etree.SubElement(root, SSD + "System", name="BrakeStop",
                              description="Braking stop: disc-brake squeal model coupled to a vehicle")
    used_units = []

    def connector(parent, name, kind, typ, unit):
        c = etree.SubElement(parent, SSD + "Connector", name=name, kind=kind)
        t = etree.SubElement(c, SSC + typ)
        if unit and unit in _SSP_UNITS:
            t.set("unit", unit)
            if unit not in used_units:
                used_units.append(unit)
        return c

    cons = etree.SubElement(system, SSD + "Connectors")
    connector(cons, "p_o", "input", "Real", "Pa")
    pb = etree.SubElement(etree.SubElement(system, SSD + "ParameterBindings"), SSD + "ParameterBinding")
    pv = etree.SubElement(pb, SSD + "ParameterValues")
    pset = etree.SubElement(pv, SSV + "ParameterSet", version="1.0", name="BrakeStopParameters")
    plist = etree.SubElement(pset, SSV + "Parameters")
    for name, typ, value, unit in params:
        pe = etree.SubElement(plist, SSV + "Parameter", name=name)
        if typ == "Real":
            e = etree.SubElement(pe, SSV + "Real", value=repr(float(value)))
            if unit and unit in _SSP_UNITS:
                e.set("unit", unit)
                if unit not in used_units:
                    used_units.append(unit)
        elif typ == "Boolean":
            etree.SubElement(pe, SSV + "Boolean", value="true" if value else "false")
        else:
            etree.SubElement(pe, SSV + "Integer", value=str(int(value)))
    elements = etree.SubElement(system, SSD + "Elements")
    comps = {}
    for cname, src in (("brake", brake_fmu), ("vehicle", vehicle_fmu)):
        comp = etree.SubElement(elements, SSD + "Component", name=cname, type="application/x-fmu-sharedlibrary",
                                source=f"resources/{Path(src).name}")
        comps[cname] = etree.SubElement(comp, SSD + "Connectors")
    units_of = {"brake": u_b, "vehicle": u_v}
    for cname, name, kind, typ, unit in SSP_CONNECTORS:
        md_unit = units_of[cname].get(name)
        if name not in (var_b if cname == "brake" else var_v):
            raise CosimError(f"{cname} FMU has no variable {name!r}")
        if unit is not None and md_unit is not None and md_unit != unit:
            raise CosimError(f"unit of {cname}.{name}: FMU says {md_unit!r}, the SSP table {unit!r}")
        connector(comps[cname], name, kind, typ, unit)
    conns = etree.SubElement(system, SSD + "Connections")
    for se, sc, ee, ec in SSP_CONNECTIONS:
        c = etree.SubElement(conns, SSD + "Connection", startConnector=sc, endElement=ee, endConnector=ec)
        if se is not None:
            c.set("startElement", se)
            # startElement must precede startConnector for readability only; order is irrelevant in XML
    units = etree.SubElement(root, SSD + "Units")
    for u in used_units:
        ue = etree.SubElement(units, SSC + "Unit", name=u)
        bu = etree.SubElement(ue, SSC + "BaseUnit")
        for k, e in _SSP_UNITS[u].items():
            bu.set(k, str(e))
    etree.SubElement(root, SSD + "DefaultExperiment", startTime="0.0", stopTime=repr(float(stop_time)))
    xml = etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", xml)
        zf.write(brake_fmu, f"resources/{Path(brake_fmu).name}")
        zf.write(vehicle_fmu, f"resources/{Path(vehicle_fmu).name}")
    return path


def ssp_parameter_set(ssp_path):
    """The system-level ParameterSet of an SSP written by :func:`write_ssp`, with Python-typed values.

    fmpy's ``set_value`` compares Boolean values with ``!= 0.0``, so the
    string "false" would become True: values are converted here.
    """
    from fmpy.ssp.ssd import read_ssd
    ssd = read_ssd(str(ssp_path))
    sets = [pv for b in ssd.system.parameterBindings for pv in b.parameterValues]
    if not sets:
        return None
    ps = sets[0]
    for p in ps.parameters:
        p.value = _convert(p.type, p.value)
    return ps


def run_ssp(ssp_path, n_steps, step=DEFAULT_STEP, pressure=None):
    """Run an SSP from :func:`write_ssp` with ``fmpy.ssp.simulate_ssp``.

    ``simulate_ssp`` is a Jacobi master whose connectors start at 0 and whose
    system inputs reach the components one step late (the input function is
    sampled at the start of a step, the connection is applied after it).  To
    feed the brake p_o(t_k) during step k this passes ``p_o(t + step)`` as the
    input function, so the run equals :func:`run_stop` with
    ``ordering="jacobi", initial_exchange=False`` and a command with
    p_o(0) = 0.  Returns fmpy's structured array (row i holds the outputs
    at t_{i+1} although fmpy labels it with t_i).
    """
    from fmpy.ssp.simulation import simulate_ssp

    P = default_pressure() if pressure is None else as_profile(pressure)
    return simulate_ssp(str(ssp_path), start_time=0.0, stop_time=(n_steps - 0.5) * step, step_size=step,
                        parameter_set=ssp_parameter_set(ssp_path), input={"p_o": lambda t: float(P(t + step))})


# =============================================================================
# CLI: brakesqueal stop
# =============================================================================
def add_stop_parser(sub):
    """Register ``brakesqueal stop`` on an argparse subparsers object (see brakesqueal.cli)."""
    d = VehicleParams()
    p = sub.add_parser(
        "stop", help="co-simulate a braking stop (DiscBrake.fmu + Vehicle.fmu) and listen to the squeal",
        description="Couple DiscBrake.fmu and Vehicle.fmu with a fixed-step fmpy master, stop the vehicle "
                    "with a ramp-and-hold pad pressure and write stop.csv, PNG plots, a WAV of the squeal "
                    "and summary.json into --out.  Defaults: a squealing stop (docs/cosim.md).")
    p.add_argument("--v0", type=float, default=d.v0, metavar="M_PER_S", help=f"initial speed, m/s (default {d.v0:g})")
    p.add_argument("--p-o", type=float, default=P_TABLE1, metavar="PA",
                   help=f"held pad pre-stress p_o, Pa (default {P_TABLE1:.6g} = Table 1, N_o = 2000 N)")
    p.add_argument("--ramp", type=float, default=DEFAULT_RAMP, metavar="S",
                   help=f"pressure ramp time, s (default {DEFAULT_RAMP:g})")
    p.add_argument("--pressure-table", metavar="CSV", help="p_o(t) table (time s, pressure Pa) instead of the ramp")
    p.add_argument("--step", type=float, default=DEFAULT_STEP, metavar="S",
                   help="communication step, s (default 1/44100)")
    p.add_argument("--out", metavar="DIR", help="output directory for stop.csv, *.png, stop_squeal.wav, summary.json")
    p.add_argument("--linear", action="store_true", help="linear model Eq. (36) instead of the nonlinear contact model")
    p.add_argument("--jacobi", action="store_true", help="Jacobi instead of Gauss-Seidel coupling")
    p.add_argument("--mass", type=float, default=d.mass, metavar="KG", help=f"vehicle mass, kg (default {d.mass:g})")
    p.add_argument("--wheel-radius", type=float, default=d.wheel_radius, metavar="M",
                   help=f"rolling radius, m (default {d.wheel_radius:g})")
    p.add_argument("--n-braked", type=int, default=d.n_braked, metavar="N",
                   help=f"braked wheels (default {d.n_braked})")
    p.add_argument("--grade", type=float, default=d.grade, metavar="RAD", help="road grade, rad (default 0)")
    p.add_argument("--zeta", type=float, default=DEFAULT_BRAKE["zeta"], help="modal damping ratio (default 0)")
    p.add_argument("--seed", type=float, default=DEFAULT_SEED, metavar="A1",
                   help=f"initial a1, m kg^1/2 (default {DEFAULT_SEED:g})")
    p.add_argument("--threshold", type=float, default=SQUEAL_THRESHOLD, metavar="E",
                   help=f"squeal threshold on the amplitude envelope, m kg^1/2 (default {SQUEAL_THRESHOLD:g})")
    p.add_argument("--t-max", type=float, default=30.0, metavar="S", help="give up after this time, s")
    p.add_argument("--fmu-dir", metavar="DIR", help="directory with (or for) DiscBrake.fmu and Vehicle.fmu")
    p.add_argument("--ssp", action="store_true", help="also write BrakeStop.ssp of the run into --out")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    p.set_defaults(func=_run_stop_cli)
    return p


def _run_stop_cli(args):
    from .cli import CLIError, print_json

    say = (lambda m: None) if args.quiet else (lambda m: print(f"[stop] {m}", file=sys.stderr, flush=True))
    wall0 = _time.perf_counter()
    try:
        vp = VehicleParams().updated(v0=args.v0, mass=args.mass, wheel_radius=args.wheel_radius,
                                     n_braked=args.n_braked, grade=args.grade)
        if args.pressure_table:
            from .pressure import TablePressure
            P = TablePressure.from_csv(args.pressure_table)
        else:
            P = default_pressure(args.p_o, args.ramp)
        check_range("--step", args.step, 0.0, 1.0, unit="s")
        check_range("--zeta", args.zeta, 0.0, 1.0, lo_open=False, unit="1")
        check_range("--seed", args.seed, -1.0, 1.0, unit="m kg^1/2")
        check_range("--threshold", args.threshold, 0.0, None, unit="m kg^1/2")
    except ValueError as e:
        raise CLIError(str(e)) from None
    if 1.0 / args.step < 2.5 * 6.8e3:
        say(f"warning: step {args.step:g} s samples the ~6.8 kHz squeal at {1 / args.step:.0f} Hz (< 17 kHz): "
            "the WAV and the frequency estimate will be aliased")
    try:
        bf, vf = find_fmus(args.fmu_dir, log=say)
    except CosimError as e:
        raise CLIError(str(e)) from None
    brake = {"nonlinear": not args.linear, "zeta": args.zeta, "a1_start": args.seed}
    say(f"{'linear' if args.linear else 'nonlinear'} stop from v0 = {vp.v0:g} m/s, step {args.step:.6g} s "
        f"({bf.parent})")
    try:
        res = run_stop(bf, vf, vehicle=vp, brake=brake, pressure=P, step=args.step,
                       ordering="jacobi" if args.jacobi else "gauss-seidel", t_max=args.t_max,
                       progress=None if args.quiet else True, squeal_threshold=args.threshold)
    except (CosimError, ValueError) as e:
        raise CLIError(str(e)) from None
    if args.out:
        summ = res.write_all(args.out)
        if args.ssp:
            summ["files"]["ssp"] = str(write_ssp(Path(args.out) / "BrakeStop.ssp", bf, vf, vehicle=vp, brake=brake,
                                                 step=args.step, stop_time=float(res.time[-1])))
    else:
        summ = res.summary()
    summ["total_wall_s"] = _time.perf_counter() - wall0
    if not res.stopped:
        say(f"warning: the vehicle did not stop within t_max = {args.t_max:g} s")
    if args.json:
        print_json(summ)
    else:
        _print_summary(summ)
    if args.out:
        f = summ["files"]
        print(f"figures: {', '.join(f['png'])}\nsound:   {f['wav']}\ndata:    {f['csv']}, {f['json']}",
              file=sys.stderr if args.json else sys.stdout)
    return 0


def _print_summary(s):
    def fmt(x, unit="", spec=".4g"):
        return "none" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:{spec}}{unit}"
    print(f"stop: {fmt(s['stop_time_s'], ' s')} over {fmt(s['stop_distance_m'], ' m')} "
          f"({s['model']} brake, {s['vehicle']['mass_kg']:g} kg from {s['vehicle']['v0_m_s']:g} m/s)")
    print(f"energy: 1/2 m v0^2 = {fmt(s['kinetic_energy_J'], ' J')}, brakes {fmt(s['brake_work_J'], ' J')}, "
          f"resistance {fmt(s['resistance_work_J'], ' J')}, balance error {fmt(s['energy_balance_error_rel'], '', '.2e')}")
    if s["squeal_onset_s"] is None:
        print("squeal: none (envelope below the threshold)")
    else:
        print(f"squeal: {fmt(s['squeal_onset_s'], ' s')} .. {fmt(s['squeal_end_s'], ' s')} at "
              f"{fmt(s['squeal_frequency_hz'], ' Hz', '.1f')}, max amplitude {fmt(s['max_a_amplitude'], ' m kg^1/2')}")
    print(f"wall: {fmt(s['wall_s'], ' s', '.1f')}")
