"""One variable table per model: slave registration, FMI runtime and modelDescription post-processing.

Every co-simulation slave of this project (``DiscBrake``, ``Vehicle``, ...) is a
subclass of :class:`TableSlave` that declares

* ``MODEL_NAME``  - the FMI model identifier,
* ``VARIABLES``   - a tuple of :class:`Var` (the single source of truth), and
* a few adapter hooks (:meth:`TableSlave.build_model` etc.) that call the
  physics package.

The same table drives

1. the registration of pythonfmu ``Real``/``Integer``/``Boolean`` variables
   (value reference = position in the table),
2. the runtime: range checks of every set value, the FMI mode machine, output
   bounds, exception-safe callbacks and the complete FMU state, and
3. :func:`postprocess_model_description`, which rewrites pythonfmu's
   ``modelDescription.xml`` with lxml: UnitDefinitions (SI base-unit exponents
   and display units), unit/description/min/max/nominal on every Real,
   ModelStructure (Outputs and InitialUnknowns with dependencies) and a
   DefaultExperiment, in the element order of the FMI 2.0 schema.

Error reporting
---------------
pythonfmu 0.7 turns a Python exception escaping a callback into ``fmi2Fatal``
(and destroys the Python instance).  No callback of :class:`TableSlave` lets an
exception escape: every failure is logged with ``Fmi2Status.error`` or
``Fmi2Status.discard`` and the callback returns a harmless value (``False``
from ``do_step``).  The FMU's binary (``fmi2_status_shim.c``, built by
``build_fmu.py``) wraps pythonfmu's library and returns the worst status
logged during a call as that call's FMI status; see docs/fmu.md.

This module has no dependency on the physics package.
"""
from __future__ import annotations

import json
import math
import uuid
from dataclasses import dataclass
from typing import Any, ClassVar, Dict, Iterable, List, Optional, Sequence, Tuple

from pythonfmu import Boolean, Fmi2Slave, Integer, Real
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability

__all__ = [
    "Var", "UnitDef", "UNITS", "FmuError", "TableSlave", "Experiment",
    "postprocess_model_description", "schema_errors", "variables_markdown", "STATE_FORMAT",
]

#: version tag of the serialized FMU state
STATE_FORMAT = 1


# =============================================================================
# units
# =============================================================================
@dataclass(frozen=True)
class UnitDef:
    """An FMI 2.0 ``Unit``: SI base-unit exponents and display units.

    Attributes
    ----------
    base : dict or None
        Exponents of kg, m, s, A, K, mol, cd, rad (integers, FMI 2.0).  ``None``
        means no ``BaseUnit`` element: the unit is not expressible with integer
        exponents (FMI 2.0 makes ``BaseUnit`` optional).
    display : tuple of (name, factor, offset)
        ``value_display = factor * value + offset``.
    note : str
        Human-readable meaning (docs).
    """

    base: Optional[Dict[str, int]]
    display: Tuple[Tuple[str, float, float], ...] = ()
    note: str = ""


_RPM = 30.0 / math.pi
_DEG = 180.0 / math.pi

#: every unit any table of this project may use
UNITS: Dict[str, UnitDef] = {
    "1": UnitDef({}, (), "dimensionless"),
    "m": UnitDef({"m": 1}, (("mm", 1e3, 0.0), ("um", 1e6, 0.0)), "metre"),
    "s": UnitDef({"s": 1}, (("ms", 1e3, 0.0),), "second"),
    "kg": UnitDef({"kg": 1}, (), "kilogram"),
    "N": UnitDef({"kg": 1, "m": 1, "s": -2}, (("kN", 1e-3, 0.0),), "newton"),
    "Pa": UnitDef({"kg": 1, "m": -1, "s": -2}, (("bar", 1e-5, 0.0), ("MPa", 1e-6, 0.0), ("GPa", 1e-9, 0.0)),
                  "pascal"),
    "rad": UnitDef({"rad": 1}, (("deg", _DEG, 0.0),), "radian"),
    "rad/s": UnitDef({"rad": 1, "s": -1}, (("rpm", _RPM, 0.0),), "radian per second"),
    "m/s": UnitDef({"m": 1, "s": -1}, (("km/h", 3.6, 0.0),), "metre per second"),
    "m/s2": UnitDef({"m": 1, "s": -2}, (), "metre per second squared"),
    "s/m": UnitDef({"s": 1, "m": -1}, (), "second per metre (friction-curve rates)"),
    "N.m": UnitDef({"kg": 1, "m": 2, "s": -2}, (), "newton metre"),
    "J": UnitDef({"kg": 1, "m": 2, "s": -2}, (("kJ", 1e-3, 0.0),), "joule"),
    "m2": UnitDef({"m": 2}, (), "square metre"),
    "N/m3": UnitDef({"kg": 1, "m": -2, "s": -2}, (("N/mm3", 1e-9, 0.0),), "newton per cubic metre"),
    "kg/m3": UnitDef({"kg": 1, "m": -3}, (), "kilogram per cubic metre"),
    "m2.kg/s": UnitDef({"kg": 1, "m": 2, "s": -1}, (), "wave index psi = a2' a1 - a2 a1'"),
    # modal coordinates of mass-normalised modes carry kg^(1/2): FMI 2.0 BaseUnit
    # exponents are integers, so these units declare no BaseUnit (no SI mapping).
    "m.kg0.5": UnitDef(None, (), "metre times square-root kilogram (modal coordinate)"),
    "m.kg0.5/s": UnitDef(None, (), "metre times square-root kilogram per second (modal rate)"),
}

_BASE_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


# =============================================================================
# the table
# =============================================================================
_CAUSALITIES = {"parameter", "calculatedParameter", "input", "output", "local"}
_VARIABILITIES = {"constant", "fixed", "tunable", "discrete", "continuous"}
_TYPES = {"Real", "Integer", "Boolean"}


@dataclass(frozen=True)
class Var:
    """One FMI scalar variable of a model's table.

    Parameters
    ----------
    name : str
        FMI name (also the key of the model adapter's value dicts).
    causality : {"parameter", "input", "output", "local", "calculatedParameter"}
    variability : {"fixed", "tunable", "continuous", "discrete", "constant"}
    unit : str or None
        Key of :data:`UNITS` (Real only; required for Reals).
    description : str
        One line: meaning, with SI unit where useful.
    start : float, int or bool or None
        Start value (parameters and inputs; outputs are calculated).
    min, max : number or None
        Inclusive bounds.  Set values outside are rejected with fmi2Error;
        outputs outside make ``fmi2DoStep`` return fmi2Discard (state kept).
    nominal : float or None
        Nominal magnitude (Real only).
    type : {"Real", "Integer", "Boolean"}
    display_unit : str or None
        Default display unit (one of the unit's display units).
    initial : {"exact", "approx", "calculated"} or None
        ``None``: "exact" for parameters, none for inputs, "calculated" for outputs.
    depends : tuple of str or None
        Outputs only: knowns (inputs) with direct feedthrough at a communication
        point; ``()`` = none.  Written to ``ModelStructure/Outputs``.
    initial_depends : tuple of str or None
        Outputs only: knowns (inputs and exact parameters) the initial value
        depends on.  Written to ``ModelStructure/InitialUnknowns``.
    """

    name: str
    causality: str
    variability: str
    unit: Optional[str] = None
    description: str = ""
    start: Any = None
    min: Any = None
    max: Any = None
    nominal: Optional[float] = None
    type: str = "Real"
    display_unit: Optional[str] = None
    initial: Optional[str] = None
    depends: Optional[Tuple[str, ...]] = None
    initial_depends: Optional[Tuple[str, ...]] = None

    def __post_init__(self):
        if self.causality not in _CAUSALITIES:
            raise ValueError(f"{self.name}: causality {self.causality!r} not in {_CAUSALITIES}")
        if self.variability not in _VARIABILITIES:
            raise ValueError(f"{self.name}: variability {self.variability!r} not in {_VARIABILITIES}")
        if self.type not in _TYPES:
            raise ValueError(f"{self.name}: type {self.type!r} not in {_TYPES}")
        if self.type == "Real":
            if self.unit not in UNITS:
                raise ValueError(f"{self.name}: unit {self.unit!r} is not in fmu_vars.UNITS")
            if self.display_unit is not None and self.display_unit not in [d[0] for d in UNITS[self.unit].display]:
                raise ValueError(f"{self.name}: display unit {self.display_unit!r} is not defined for {self.unit!r}")
            if self.min is None or self.max is None or self.nominal is None:
                raise ValueError(f"{self.name}: every Real needs min, max and nominal")
        elif self.unit is not None or self.display_unit is not None or self.nominal is not None:
            raise ValueError(f"{self.name}: only Reals carry unit/display_unit/nominal")
        if self.is_output:
            if self.start is not None:
                raise ValueError(f"{self.name}: outputs are calculated and have no start value")
            if self.depends is None or self.initial_depends is None:
                raise ValueError(f"{self.name}: outputs need depends and initial_depends")
        elif self.start is None:
            raise ValueError(f"{self.name}: parameters and inputs need a start value")

    @property
    def is_output(self):
        return self.causality == "output"

    @property
    def is_input(self):
        return self.causality == "input"

    @property
    def is_parameter(self):
        return self.causality == "parameter"

    @property
    def effective_initial(self):
        """The ``initial`` attribute written to the XML (None = omitted)."""
        if self.initial is not None:
            return self.initial
        if self.is_parameter:
            return "exact"
        if self.is_output:
            return "calculated"
        return None

    def coerce(self, value):
        """Convert and check a value set through FMI; raise :class:`FmuError` naming the variable."""
        u = f" {self.unit}" if self.unit and self.unit != "1" else ""
        if self.type == "Boolean":
            return bool(value)
        if self.type == "Integer":
            try:
                v = int(value)
            except (TypeError, ValueError, OverflowError):
                raise FmuError(f"{self.name} = {value!r} is not an integer") from None
        else:
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise FmuError(f"{self.name} = {value!r} is not a number") from None
            if not math.isfinite(v):
                raise FmuError(f"{self.name} = {v!r}{u} is not a finite number")
        if (self.min is not None and v < self.min) or (self.max is not None and v > self.max):
            raise FmuError(f"{self.name} = {v!r}{u} is outside the allowed range "
                           f"[{self.min!r}, {self.max!r}]{u}")
        return v


@dataclass(frozen=True)
class Experiment:
    """DefaultExperiment of a model (s)."""

    start_time: float = 0.0
    stop_time: float = 1.0
    step_size: float = 1e-3
    tolerance: Optional[float] = None


class FmuError(Exception):
    """A reportable FMI usage or model error (logged, never propagated to pythonfmu).

    Parameters
    ----------
    message : str
    status : Fmi2Status
        ``error`` (default) or ``discard`` (the step may be retried).
    """

    def __init__(self, message, status=Fmi2Status.error):
        super().__init__(message)
        self.status = status


# =============================================================================
# runtime
# =============================================================================
_MODE_INSTANTIATED, _MODE_INIT, _MODE_STEP, _MODE_TERMINATED = "instantiated", "initialization", "step", "terminated"

_PY_CAUSALITY = {c.name: c for c in Fmi2Causality}
_PY_VARIABILITY = {v.name: v for v in Fmi2Variability}
_PY_INITIAL = {i.name: i for i in Fmi2Initial}
_PY_TYPE = {"Real": Real, "Integer": Integer, "Boolean": Boolean}


def _fmt(v):
    return repr(v) if isinstance(v, float) else str(v)


class TableSlave(Fmi2Slave):
    """Generic FMI 2.0 co-simulation slave driven by ``VARIABLES``.

    Subclasses set ``MODEL_NAME``, ``VARIABLES``, ``EXPERIMENT``, optionally
    ``DESCRIPTION`` and ``VERSION``, and implement the adapter hooks
    :meth:`build_model`, :meth:`apply_inputs`, :meth:`step_model`,
    :meth:`model_outputs`, :meth:`model_time`, :meth:`get_model_state` and
    :meth:`set_model_state`.  They must not override the FMI callbacks.

    Semantics: parameters may be set until ``fmi2ExitInitializationMode``;
    inputs at any time (held constant over the next step); outputs refer to
    the end of the last step (or to the initial state).
    """

    MODEL_NAME: ClassVar[str] = ""
    VARIABLES: ClassVar[Tuple[Var, ...]] = ()
    EXPERIMENT: ClassVar[Experiment] = Experiment()
    DESCRIPTION: ClassVar[str] = ""
    VERSION: ClassVar[str] = ""
    #: relative tolerance of the currentCommunicationPoint check
    TIME_RTOL: ClassVar[float] = 1e-9

    # pythonfmu reads these class attributes when writing the XML
    author = None
    license = None
    copyright = None

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        cls = type(self)
        self.modelName = cls.MODEL_NAME
        self.description = cls.DESCRIPTION or None
        self.version = cls.VERSION or None
        ex = cls.EXPERIMENT
        self.default_experiment = DefaultExperiment(ex.start_time, ex.stop_time, ex.step_size, ex.tolerance)
        self._vars = cls.VARIABLES
        self._index = {v.name: i for i, v in enumerate(self._vars)}
        self._v: List[Any] = [v.start if not v.is_output else (0 if v.type != "Real" else 0.0) for v in self._vars]
        self._vr_of_type = {t: frozenset(i for i, v in enumerate(self._vars) if v.type == t) for t in _TYPES}
        self._outputs = tuple((i, v) for i, v in enumerate(self._vars) if v.is_output)
        self._out_vrs = frozenset(i for i, _ in self._outputs)
        self._out_spec = tuple((i, v.name, v.type, v.min, v.max) for i, v in self._outputs)
        self._in_real_vrs = frozenset(i for i, v in enumerate(self._vars) if v.is_input and v.type == "Real")
        self._mode = _MODE_INSTANTIATED
        self._start_time = float(ex.start_time)
        self._model = None
        self._model_key = None
        self._stale = True          # outputs must be recomputed before the next get
        for i, v in enumerate(self._vars):
            kw = dict(causality=_PY_CAUSALITY[v.causality], variability=_PY_VARIABILITY[v.variability],
                      description=v.description or None,
                      getter=(lambda i=i: self._v[i]), setter=(lambda x, i=i: self._set_values([i], [x])))
            init = v.effective_initial
            if init is not None and not v.is_output:
                kw["initial"] = _PY_INITIAL[init]
            self.register_variable(_PY_TYPE[v.type](v.name, **kw), nested=False)

    # ------------------------------------------------------------------ hooks
    def build_model(self, values: Dict[str, Any], start_time: float):
        """Create the model from the current parameter and input values (raise ValueError)."""
        raise NotImplementedError

    def apply_inputs(self, model, values: Dict[str, Any]):
        """Pass the current input values to ``model`` (raise ValueError to reject)."""
        raise NotImplementedError

    def step_model(self, model, h: float):
        """Advance by ``h`` s; raise FloatingPointError (discard) or ValueError (error)."""
        raise NotImplementedError

    def model_outputs(self, model) -> Dict[str, Any]:
        """Dict of output name -> value at the model's current time."""
        raise NotImplementedError

    def model_time(self, model) -> float:
        raise NotImplementedError

    def get_model_state(self, model):
        """JSON-serialisable complete state of ``model``."""
        raise NotImplementedError

    def snapshot_model(self, model):
        """Cheap in-memory copy of the state taken before every step (default: get_model_state)."""
        return self.get_model_state(model)

    def set_model_state(self, model, state):
        raise NotImplementedError

    # ---------------------------------------------------------------- helpers
    def values(self) -> Dict[str, Any]:
        """Current values of all parameters and inputs by name."""
        return {v.name: self._v[i] for i, v in enumerate(self._vars) if not v.is_output}

    def _input_values(self) -> Dict[str, Any]:
        """Current values of the inputs only (the per-step path of :meth:`apply_inputs`)."""
        items = self.__dict__.get("_input_items")
        if items is None:
            items = self._input_items = [(v.name, i) for i, v in enumerate(self._vars) if v.is_input]
        v = self._v
        return {name: v[i] for name, i in items}

    def _report(self, exc, where):
        if isinstance(exc, FmuError):
            status, msg = exc.status, str(exc)
        else:
            status, msg = Fmi2Status.error, f"internal error: {type(exc).__name__}: {exc}"
        self.log(f"{self.MODEL_NAME} {where}: {msg}".replace("%", " pct"), status=status)

    def _param_key(self):
        return tuple(self._v[i] for i, v in enumerate(self._vars) if v.is_parameter)

    def _ensure_model(self):
        """Build the model lazily (initialization mode, initial unknowns)."""
        key = self._param_key()
        if self._model is None or self._model_key != key:
            self._model = None
            try:
                model = self.build_model(self.values(), self._start_time)
            except FmuError:
                raise
            except ImportError as e:
                raise FmuError(f"model could not be built: {type(e).__name__}: {e}") from None
            except (ValueError, TypeError, ArithmeticError) as e:
                raise FmuError(f"invalid parameters: {e}") from None
            self._model, self._model_key = model, key
            self._stale = True
        return self._model

    def _collect_outputs(self, model):
        """Outputs of ``model`` as {vr: value}; raise FmuError(discard) if non-finite or out of bounds."""
        out = self.model_outputs(model)
        res = {}
        isfinite = math.isfinite
        for i, name, typ, lo, hi in self._out_spec:
            x = out[name]
            if typ == "Real":
                x = float(x)
                ok = isfinite(x) and lo <= x <= hi
            else:
                x = int(x) if typ == "Integer" else bool(x)
                ok = (lo is None or x >= lo) and (hi is None or x <= hi)
            if not ok:
                self._output_violation(i, x)
            res[i] = x
        return res

    def _output_violation(self, i, x):
        v = self._vars[i]
        if v.type == "Real" and not math.isfinite(x):
            raise FmuError(f"output {v.name} = {x!r} is not finite", Fmi2Status.discard)
        u = f" {v.unit}" if v.unit and v.unit != "1" else ""
        raise FmuError(f"output {v.name} = {x!r}{u} is outside its declared range "
                       f"[{v.min!r}, {v.max!r}]{u} (model validity exceeded)", Fmi2Status.discard)

    def _refresh_outputs(self):
        model = self._ensure_model()
        for i, x in self._collect_outputs(model).items():
            self._v[i] = x
        self._stale = False

    def _get(self, vrs, kind):
        if not self._vr_of_type[kind].issuperset(vrs):
            bad = [vr for vr in vrs if vr not in self._vr_of_type[kind]]
            raise FmuError(f"value reference(s) {bad} are not {kind} variables of {self.MODEL_NAME}")
        if self._stale and not self._out_vrs.isdisjoint(vrs):
            try:
                self._refresh_outputs()
            except FmuError as e:
                if any(self._vars[vr].is_output for vr in vrs):
                    raise
                # parameters and inputs can still be read
                self._report(e, "outputs")
        v = self._v
        return [v[vr] for vr in vrs]

    def _safe_get(self, vrs, kind, where):
        try:
            return self._get(vrs, kind)
        except Exception as e:  # noqa: BLE001 - must never reach pythonfmu
            self._report(e, where)
            dflt = {"Real": 0.0, "Integer": 0, "Boolean": False}[kind]
            out = []
            for vr in vrs:
                try:
                    out.append(self._v[vr] if self._vars[vr].type == kind and not self._vars[vr].is_output else dflt)
                except (IndexError, TypeError):
                    out.append(dflt)
            return out

    def _set_values(self, vrs, values, kind=None):
        v = self._v
        if (kind == "Real" and self._mode != _MODE_TERMINATED and self._in_real_vrs.issuperset(vrs)
                and all(x == v[vr] for vr, x in zip(vrs, values))):
            return  # unchanged inputs (the common case of a master setting every input each step)
        errors = []
        inputs_changed = False
        old = list(self._v)
        for vr, x in zip(vrs, values):
            try:
                try:
                    var = self._vars[vr]
                except (IndexError, TypeError):
                    raise FmuError(f"value reference {vr!r} does not exist") from None
                if kind is not None and var.type != kind:
                    raise FmuError(f"{var.name} (value reference {vr}) is a {var.type}, not a {kind}")
                if var.is_output:
                    raise FmuError(f"{var.name} is an output and cannot be set")
                if var.is_parameter and self._mode not in (_MODE_INSTANTIATED, _MODE_INIT):
                    raise FmuError(f"{var.name} = {_fmt(x)}: parameter with variability "
                                   f"'{var.variability}' cannot be set after initialization")
                if self._mode == _MODE_TERMINATED:
                    raise FmuError(f"{var.name} cannot be set after fmi2Terminate")
                val = var.coerce(x)
                if val != self._v[vr] or type(val) is not type(self._v[vr]):
                    self._v[vr] = val
                    if var.is_input:
                        inputs_changed = True
                    else:
                        self._stale = True
            except FmuError as e:
                errors.append(e)
        if inputs_changed and self._model is not None:
            try:
                self.apply_inputs(self._model, self._input_values())
            except (ValueError, TypeError, ArithmeticError) as e:
                for i, var in enumerate(self._vars):
                    if var.is_input:
                        self._v[i] = old[i]
                self.apply_inputs(self._model, self._input_values())
                errors.append(FmuError(f"inputs rejected by the model: {e}"))
        if inputs_changed:
            self._stale = True
        if errors:
            raise FmuError("; ".join(str(e) for e in errors))

    # ---------------------------------------------------------- FMI callbacks
    def setup_experiment(self, start_time=0.0, stop_time=None, tolerance=None):
        try:
            if self._mode != _MODE_INSTANTIATED:
                raise FmuError(f"fmi2SetupExperiment is only allowed before initialization (mode: {self._mode})")
            t0 = float(start_time)
            if not math.isfinite(t0):
                raise FmuError(f"startTime = {t0!r} s is not finite")
            self._start_time = t0
        except Exception as e:  # noqa: BLE001
            self._report(e, "fmi2SetupExperiment")

    def enter_initialization_mode(self):
        try:
            if self._mode != _MODE_INSTANTIATED:
                raise FmuError(f"fmi2EnterInitializationMode not allowed in mode '{self._mode}'")
            self._mode = _MODE_INIT
        except Exception as e:  # noqa: BLE001
            self._report(e, "fmi2EnterInitializationMode")

    def exit_initialization_mode(self):
        try:
            if self._mode != _MODE_INIT:
                raise FmuError(f"fmi2ExitInitializationMode not allowed in mode '{self._mode}'")
            self._refresh_outputs()
            self._mode = _MODE_STEP
        except Exception as e:  # noqa: BLE001
            self._report(e, "fmi2ExitInitializationMode")

    def do_step(self, current_time, step_size):
        try:
            if self._mode != _MODE_STEP:
                raise FmuError(f"fmi2DoStep not allowed in mode '{self._mode}'")
            h = float(step_size)
            if not (math.isfinite(h) and h > 0.0):
                raise FmuError(f"communicationStepSize h = {h!r} s must be a finite number > 0")
            model = self._model
            t = self.model_time(model)
            tc = float(current_time)
            if not abs(tc - t) <= self.TIME_RTOL * max(1.0, abs(t)):
                raise FmuError(f"currentCommunicationPoint = {tc!r} s does not match the FMU time {t!r} s")
            before = self.snapshot_model(model)
            try:
                self.step_model(model, h)
                outs = self._collect_outputs(model)
            except (FloatingPointError, RuntimeWarning) as e:  # RuntimeWarning: host runs with -W error
                self.set_model_state(model, before)
                raise FmuError(f"step from t = {t!r} s with h = {h!r} s failed, state kept: {e}",
                               Fmi2Status.discard) from None
            except FmuError:
                self.set_model_state(model, before)
                raise
            except (ValueError, ArithmeticError) as e:
                self.set_model_state(model, before)
                raise FmuError(f"step from t = {t!r} s with h = {h!r} s failed, state kept: {e}") from None
            v = self._v
            for i, x in outs.items():
                v[i] = x
            self._stale = False
            return True
        except Exception as e:  # noqa: BLE001
            self._report(e, "fmi2DoStep")
            return False

    def terminate(self):
        try:
            if self._mode not in (_MODE_STEP, _MODE_INIT):
                raise FmuError(f"fmi2Terminate not allowed in mode '{self._mode}'")
            self._mode = _MODE_TERMINATED
        except Exception as e:  # noqa: BLE001
            self._report(e, "fmi2Terminate")

    def get_real(self, vrs):
        return self._safe_get(vrs, "Real", "fmi2GetReal")

    def get_integer(self, vrs):
        return self._safe_get(vrs, "Integer", "fmi2GetInteger")

    def get_boolean(self, vrs):
        return self._safe_get(vrs, "Boolean", "fmi2GetBoolean")

    def get_string(self, vrs):
        self._report(FmuError(f"{self.MODEL_NAME} has no String variables"), "fmi2GetString")
        return ["" for _ in vrs]

    def _safe_set(self, vrs, values, kind, where):
        try:
            self._set_values(list(vrs), list(values), kind)
        except Exception as e:  # noqa: BLE001
            self._report(e, where)

    def set_real(self, vrs, values):
        self._safe_set(vrs, values, "Real", "fmi2SetReal")

    def set_integer(self, vrs, values):
        self._safe_set(vrs, values, "Integer", "fmi2SetInteger")

    def set_boolean(self, vrs, values):
        self._safe_set(vrs, values, "Boolean", "fmi2SetBoolean")

    def set_string(self, vrs, values):
        self._report(FmuError(f"{self.MODEL_NAME} has no String variables"), "fmi2SetString")

    # ------------------------------------------------------------- FMU state
    def _get_fmu_state(self):
        try:
            model = self._model
            return {
                "format": STATE_FORMAT, "model": self.MODEL_NAME, "mode": self._mode,
                "start_time": self._start_time,
                "values": {v.name: self._v[i] for i, v in enumerate(self._vars) if not v.is_output},
                "model_state": None if model is None else self.get_model_state(model),
            }
        except Exception as e:  # noqa: BLE001
            self._report(e, "fmi2GetFMUstate")
            return {"invalid": f"fmi2GetFMUstate failed: {e}"}

    def _set_fmu_state(self, state):
        try:
            if not isinstance(state, dict) or "invalid" in state:
                why = state.get("invalid") if isinstance(state, dict) else f"unexpected object {type(state).__name__}"
                raise FmuError(f"invalid FMU state: {why}")
            if state.get("model") != self.MODEL_NAME or state.get("format") != STATE_FORMAT:
                raise FmuError(f"FMU state of model {state.get('model')!r} (format {state.get('format')!r}) "
                               f"cannot be restored into {self.MODEL_NAME} (format {STATE_FORMAT})")
            if state.get("mode") not in (_MODE_INSTANTIATED, _MODE_INIT, _MODE_STEP, _MODE_TERMINATED):
                raise FmuError(f"invalid FMU state: unknown mode {state.get('mode')!r}")
            vals = state["values"]
            new = list(self._v)
            for i, v in enumerate(self._vars):
                if not v.is_output:
                    new[i] = v.coerce(vals[v.name])
            saved = (list(self._v), self._mode, self._start_time, self._model, self._model_key, self._stale)
            try:
                self._v = new
                self._start_time = float(state["start_time"])
                self._mode = state["mode"]
                if state["model_state"] is None:
                    self._model, self._model_key = None, None
                    self._stale = True
                else:
                    model = self._ensure_model()
                    self.set_model_state(model, state["model_state"])
                    self.apply_inputs(model, self.values())
                    self._refresh_outputs()
            except Exception:
                self._v, self._mode, self._start_time, self._model, self._model_key, self._stale = saved
                raise
        except Exception as e:  # noqa: BLE001
            self._report(e, "fmi2SetFMUstate")

    @staticmethod
    def _fmu_state_to_bytes(state):
        try:
            return json.dumps(state, sort_keys=True).encode("utf-8")
        except Exception as e:  # noqa: BLE001 - a static method cannot log; set_fmu_state reports it
            return json.dumps({"invalid": f"state could not be serialized: {e}"}).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data):
        try:
            state = json.loads(bytes(data).decode("utf-8"))
            if not isinstance(state, dict):
                raise ValueError("not a JSON object")
            return state
        except Exception as e:  # noqa: BLE001
            return {"invalid": f"serialized FMU state could not be decoded: {type(e).__name__}: {e}"}


# =============================================================================
# modelDescription.xml post-processing (lxml)
# =============================================================================
def _num(x):
    """XML literal of a number with round-trip precision."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))


def _deterministic_guid(model_name, variables, version):
    text = json.dumps([model_name, version, [repr(v) for v in variables]], sort_keys=True)
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "brakesqueal-fmu:" + text)) + "}"


def postprocess_model_description(xml: bytes, variables: Sequence[Var], experiment: Experiment,
                                  model_name: str, description: str = "", version: str = "",
                                  generation_tool: str = "") -> Tuple[bytes, str]:
    """Rewrite pythonfmu's modelDescription.xml from the variable table.

    Parameters
    ----------
    xml : bytes
        modelDescription.xml written by pythonfmu's builder.
    variables : sequence of Var
        The model's table, in registration (value reference) order.
    experiment : Experiment
    model_name, description, version, generation_tool : str

    Returns
    -------
    (bytes, str)
        The new XML document and its GUID.

    Raises
    ------
    ValueError
        If pythonfmu's variables do not match the table (names, value
        references) or a dependency names an unknown variable.
    """
    from lxml import etree

    root = etree.fromstring(xml, etree.XMLParser(remove_blank_text=True))
    if root.tag != "fmiModelDescription" or root.get("fmiVersion") != "2.0":
        raise ValueError("not an FMI 2.0 modelDescription")
    # -- check pythonfmu's variables against the table
    old_vars = root.find("ModelVariables")
    found = [(sv.get("name"), int(sv.get("valueReference"))) for sv in old_vars.iter("ScalarVariable")]
    expected = [(v.name, i) for i, v in enumerate(variables)]
    if found != expected:
        raise ValueError(f"pythonfmu registered {found}, the table declares {expected}")
    index = {v.name: i + 1 for i, v in enumerate(variables)}  # 1-based ScalarVariable index

    guid = _deterministic_guid(model_name, variables, version)
    root.set("guid", guid)
    root.set("modelName", model_name)
    root.set("variableNamingConvention", "structured")
    if description:
        root.set("description", description)
    if version:
        root.set("version", version)
    if generation_tool:
        root.set("generationTool", generation_tool)

    cosim = root.find("CoSimulation")
    log_categories = root.find("LogCategories")
    for child in list(root):
        root.remove(child)
    root.append(cosim)

    # -- UnitDefinitions (only the units in use, in first-use order)
    used = []
    for v in variables:
        if v.unit is not None and v.unit not in used:
            used.append(v.unit)
    units_el = etree.SubElement(root, "UnitDefinitions")
    for name in used:
        ud = UNITS[name]
        u = etree.SubElement(units_el, "Unit", name=name)
        if ud.base is not None:
            b = etree.SubElement(u, "BaseUnit")
            for k in _BASE_ORDER:
                if ud.base.get(k):
                    b.set(k, str(int(ud.base[k])))
        for dname, factor, offset in ud.display:
            d = etree.SubElement(u, "DisplayUnit", name=dname, factor=_num(factor))
            if offset:
                d.set("offset", _num(offset))

    if log_categories is not None:
        root.append(log_categories)

    de = etree.SubElement(root, "DefaultExperiment", startTime=_num(experiment.start_time),
                          stopTime=_num(experiment.stop_time), stepSize=_num(experiment.step_size))
    if experiment.tolerance is not None:
        de.set("tolerance", _num(experiment.tolerance))

    # -- ModelVariables
    mv = etree.SubElement(root, "ModelVariables")
    for i, v in enumerate(variables):
        sv = etree.SubElement(mv, "ScalarVariable", name=v.name, valueReference=str(i))
        if v.description:
            sv.set("description", v.description)
        sv.set("causality", v.causality)
        sv.set("variability", v.variability)
        if v.effective_initial is not None:
            sv.set("initial", v.effective_initial)
        t = etree.SubElement(sv, v.type)
        if v.type == "Real":
            t.set("unit", v.unit)
            if v.display_unit:
                t.set("displayUnit", v.display_unit)
        if v.min is not None:
            t.set("min", _num(v.min))
        if v.max is not None:
            t.set("max", _num(v.max))
        if v.type == "Real":
            t.set("nominal", _num(v.nominal))
        if v.start is not None:
            t.set("start", _num(v.start))

    # -- ModelStructure
    def deps(names, what):
        idx = []
        for n in names:
            if n not in index:
                raise ValueError(f"{what}: unknown variable {n!r}")
            idx.append(index[n])
        return " ".join(str(k) for k in sorted(set(idx)))

    ms = etree.SubElement(root, "ModelStructure")
    outs = [(index[v.name], v) for v in variables if v.is_output]
    if outs:
        oe = etree.SubElement(ms, "Outputs")
        for k, v in outs:
            for n in v.depends:
                if not variables[index[n] - 1].is_input:
                    raise ValueError(f"{v.name}: Outputs dependency {n!r} is not an input")
            etree.SubElement(oe, "Unknown", index=str(k), dependencies=deps(v.depends, v.name))
        init = [(k, v) for k, v in outs if v.effective_initial in ("approx", "calculated")]
        if init:
            ie = etree.SubElement(ms, "InitialUnknowns")
            for k, v in init:
                for n in v.initial_depends:
                    w = variables[index[n] - 1]
                    if not (w.is_input or w.effective_initial == "exact"):
                        raise ValueError(f"{v.name}: InitialUnknowns dependency {n!r} is not a known")
                etree.SubElement(ie, "Unknown", index=str(k), dependencies=deps(v.initial_depends, v.name))

    out = etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")
    return out, guid


def schema_errors(xml: bytes) -> List[str]:
    """Validate modelDescription.xml against the FMI 2.0 XSD shipped with fmpy; return the errors."""
    from pathlib import Path

    import fmpy
    from lxml import etree

    xsd = Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"
    schema = etree.XMLSchema(etree.parse(str(xsd)))
    doc = etree.fromstring(xml)
    if schema.validate(doc):
        return []
    return [f"line {e.line}: {e.message}" for e in schema.error_log]


def variables_markdown(variables: Iterable[Var]) -> str:
    """Markdown table of a model's variables (for docs/fmu.md)."""
    rows = ["| name | causality | type | unit | start | min | max | description |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for v in variables:
        unit = v.unit or ""
        if v.display_unit:
            unit += f" (display {v.display_unit})"
        cells = [f"`{v.name}`", v.causality, v.type, unit,
                 "" if v.start is None else _num(v.start), "" if v.min is None else _num(v.min),
                 "" if v.max is None else _num(v.max), v.description.replace("|", "/")]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"
