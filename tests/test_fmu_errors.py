"""Every error path of DiscBrake.fmu through fmpy's FMU2Slave: fmi2Error / fmi2Discard, never fmi2Fatal.

Status codes: 2 = fmi2Discard, 3 = fmi2Error, 4 = fmi2Fatal.
"""
from __future__ import annotations

import math

import pytest
from fmpy.fmi1 import FMICallException

from conftest import OUTPUT_NAMES

DISCARD, ERROR, FATAL = 2, 3, 4


def _status(fn, *args, **kwargs):
    with pytest.raises(FMICallException) as e:
        fn(*args, **kwargs)
    return e.value.status


def _finite_outputs(inst):
    vals = inst.get(*OUTPUT_NAMES)
    assert all(math.isfinite(x) for x in vals), vals
    return vals


@pytest.mark.parametrize("name,value,text", [
    ("mu", 3.0, "mu = 3.0"),
    ("mu", float("nan"), "mu = nan"),
    ("zeta", -1e-3, "zeta = -0.001"),
    ("E", float("inf"), "E = inf"),
    ("a1_start", 2.0, "a1_start = 2.0"),
])
def test_invalid_real_parameter_is_error(fmu_instance, name, value, text):
    inst = fmu_instance()
    inst.slave.setupExperiment(startTime=0.0)
    assert _status(inst.set, **{name: value}) == ERROR
    assert any(text in m for m in inst.messages(ERROR)), inst.log
    # the rejected value was not applied: initialization works with the default
    inst.slave.enterInitializationMode()
    inst.slave.exitInitializationMode()
    _finite_outputs(inst)


@pytest.mark.parametrize("name,value", [("n", 0), ("friction_law", 2), ("grid_r", 0)])
def test_invalid_integer_parameter_is_error(fmu_instance, name, value):
    inst = fmu_instance()
    assert _status(inst.set, **{name: value}) == ERROR
    assert any(f"{name} = {value}" in m for m in inst.messages(ERROR)), inst.log


def test_inconsistent_parameters_fail_initialization_with_error(fmu_instance):
    inst = fmu_instance()
    inst.slave.setupExperiment(startTime=0.0)
    inst.set(r_o=0.2)  # within its own range, but larger than a_o = 0.15
    inst.slave.enterInitializationMode()
    assert _status(inst.slave.exitInitializationMode) == ERROR
    assert any("r_o = 0.2" in m for m in inst.messages(ERROR)), inst.log
    # still in initialization mode: fix the parameter and retry
    inst.set(r_o=0.142)
    inst.slave.exitInitializationMode()
    inst.step(1e-4)
    _finite_outputs(inst)


@pytest.mark.parametrize("name,value,text", [
    ("p_o", float("nan"), "p_o = nan"),
    ("p_o", -1.0, "p_o = -1.0"),
    ("Omega", float("inf"), "Omega = inf"),
    ("Omega", -5.0, "Omega = -5.0"),
    ("Omega", 2e4, "Omega = 20000.0"),
])
def test_invalid_input_is_error_and_previous_value_kept(fmu_instance, name, value, text):
    inst = fmu_instance()
    inst.init()
    inst.step(1e-4)
    before = inst.get(name)
    assert _status(inst.set, **{name: value}) == ERROR
    assert any(text in m for m in inst.messages(ERROR)), inst.log
    assert inst.get(name) == before
    inst.step(1e-4)  # the instance goes on with the previous input
    _finite_outputs(inst)


@pytest.mark.parametrize("h", [0.0, -1e-4, float("nan"), float("inf")])
def test_bad_step_size_is_error(fmu_instance, h):
    inst = fmu_instance()
    inst.init()
    inst.step(1e-4)
    before = inst.get(*OUTPUT_NAMES)
    assert _status(inst.slave.doStep, inst.t, h) == ERROR
    assert any("communicationStepSize h" in m and repr(h) in m for m in inst.messages(ERROR)), inst.log
    assert inst.get(*OUTPUT_NAMES) == before
    inst.step(1e-4)
    _finite_outputs(inst)


def test_wrong_communication_point_is_error(fmu_instance):
    inst = fmu_instance()
    inst.init()
    inst.step(1e-4)
    assert _status(inst.slave.doStep, 0.5, 1e-4) == ERROR
    assert any("currentCommunicationPoint = 0.5" in m for m in inst.messages(ERROR))


def test_mode_errors(fmu_instance):
    inst = fmu_instance()
    assert _status(inst.slave.doStep, 0.0, 1e-4) == ERROR  # before initialization
    inst.init()
    assert _status(inst.set, mu=0.3) == ERROR               # fixed parameter after initialization
    assert any("mu = 0.3" in m and "after initialization" in m for m in inst.messages(ERROR))
    assert _status(inst.set, a1=1.0) == ERROR               # outputs cannot be set
    inst.step(1e-4)


def test_bad_value_references_and_types(fmu_instance):
    inst = fmu_instance()
    inst.init()
    assert _status(inst.slave.getReal, [999]) == ERROR
    assert _status(inst.slave.getReal, [inst.vr["n"]]) == ERROR         # an Integer
    assert _status(inst.slave.setInteger, [inst.vr["mu"]], [1]) == ERROR  # a Real
    assert _status(inst.slave.getString, [0]) == ERROR
    inst.step(1e-4)
    _finite_outputs(inst)


def test_output_out_of_declared_range_is_discard_and_state_kept(fmu_instance):
    inst = fmu_instance()
    # free vibration of amplitude ~ 9e4 / omega_n ~ 2 > 1 = declared max of a1
    inst.init(a1_start=0.0, a1_dot_start=9e4)
    before = inst.get(*OUTPUT_NAMES)
    assert _status(inst.slave.doStep, 0.0, 1e-4) == DISCARD
    assert any("a1 =" in m and "declared range" in m for m in inst.messages(DISCARD)), inst.log
    assert inst.get(*OUTPUT_NAMES) == before
    inst.slave.doStep(0.0, 1e-6)  # a shorter step succeeds
    inst.t = 1e-6
    _finite_outputs(inst)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning", "ignore:invalid value:RuntimeWarning")
def test_non_finite_state_is_discard_and_state_kept(fmu_instance):
    inst = fmu_instance()
    inst.init(max_internal_step=0.1, a1_start=1e-12)
    before = inst.get(*OUTPUT_NAMES)
    # 100 s of the unstable (merged) linear model overflow the state
    st = _status(inst.slave.doStep, 0.0, 100.0)
    assert st == DISCARD, inst.log
    assert any("state kept" in m or "declared range" in m or "not finite" in m for m in inst.messages(DISCARD))
    assert inst.get(*OUTPUT_NAMES) == before
    inst.step(1e-4)
    _finite_outputs(inst)


def test_usable_after_reset(fmu_instance):
    ref = fmu_instance("ref")
    ref.init()
    for _ in range(5):
        ref.step(1e-4)
    expected = ref.get(*OUTPUT_NAMES)

    inst = fmu_instance("reset")
    inst.init()
    inst.step(1e-4)
    assert _status(inst.slave.doStep, inst.t, -1.0) == ERROR
    inst.slave.reset()
    inst.init()
    for _ in range(5):
        inst.step(1e-4)
    assert inst.get(*OUTPUT_NAMES) == expected


def test_invalid_serialized_state_is_error(fmu_instance):
    inst = fmu_instance()
    inst.init()
    st = inst.slave.deSerializeFMUstate(b"not a state")
    assert _status(inst.slave.setFMUstate, st) == ERROR
    assert any("could not be decoded" in m for m in inst.messages(ERROR))
    inst.step(1e-4)
    _finite_outputs(inst)


def test_wrong_guid_is_refused(discbrake_md, discbrake_dir):
    from fmpy.fmi2 import FMU2Slave

    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=discbrake_dir,
                  modelIdentifier="DiscBrake", instanceName="bad")
    with pytest.raises(Exception, match="Failed to instantiate"):
        s.instantiate()
    s.freeLibrary()


def test_no_error_is_fatal(fmu_instance):
    """All the error paths above in one instance: the worst status is fmi2Error, the instance survives."""
    inst = fmu_instance()
    statuses = [_status(inst.slave.doStep, 0.0, 1e-4), _status(inst.set, mu=float("nan"))]
    inst.init()
    statuses += [_status(inst.set, p_o=float("nan")), _status(inst.slave.doStep, 0.0, 0.0),
                 _status(inst.slave.getReal, [12345])]
    assert FATAL not in statuses and set(statuses) == {ERROR}
    assert not any(s >= FATAL for s, _, _ in inst.log)
    inst.step(1e-4)
    _finite_outputs(inst)
