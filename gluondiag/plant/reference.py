"""An independent solution of the plant, for checking the FMU's accuracy.

It starts from the same Modelica source (through pymoca and the exporter's sorting) but shares
nothing else with the FMU: the whole state [x_s; x_f] is integrated together by classic RK4 at
a fixed step (default 4× finer than the FMU's fast step), and the inputs come straight from the
CasADi motion (analytic q_ref, q̇_ref; inverse dynamics at every stage time) instead of the FMU's
1 kHz tables. Sample-and-hold terms of the model (background vibration) switch on multiples of
their period; the RK4 steps are aligned with them and the first and last stages are evaluated
just inside each step, so the reference integrates them exactly.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from ..labels import N_JOINTS
from ..robot import actuator_torque
from ..robot.compiled import compile_function
from ..robot.motions import MOTIONS
from . import codegen, explicit_ode
from .build import MODEL_NAME, default_paths
from .driver import Scenario

DEFAULT_STEP_S = codegen.DEFAULT_FAST_STEP_S / 4


@lru_cache(maxsize=1)
def _model() -> explicit_ode.ExplicitModel:
    return explicit_ode.load(default_paths()[0], MODEL_NAME)


@lru_cache(maxsize=4)
def _stepper(steps_per_sample: int, step: float):
    """Compiled (x, t0, U, p) -> (x after one output interval, outputs there).

    ``U`` holds the inputs at every RK4 stage time, (n_u, 2 * steps + 1).
    """
    m = _model()
    x = ca.vertcat(m.xs, m.xf)
    ns, nu = m.xs.numel(), m.u.numel()
    rhs = ca.Function("full_rhs", [m.t, x, m.u, m.p],
                      [ca.vertcat(m.slow_rhs, ca.mtimes(m.fast_matrix, m.xf) + m.fast_force)])
    t, stages = ca.SX.sym("t"), ca.SX.sym("stages", 3 * nu)
    u0, um, u1 = stages[:nu], stages[nu:2 * nu], stages[2 * nu:]
    k1 = rhs(t + step * 1e-9, x, u0, m.p)  # right limit of the step
    k2 = rhs(t + step / 2, x + step / 2 * k1, um, m.p)
    k3 = rhs(t + step / 2, x + step / 2 * k2, um, m.p)
    k4 = rhs(t + step * (1 - 1e-9), x + step * k3, u1, m.p)  # left limit
    rk4 = ca.Function("rk4_step", [x, t, stages, m.p], [x + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    march = rk4.mapaccum("rk4_march", steps_per_sample)
    x0, t0 = ca.MX.sym("x0", x.numel()), ca.MX.sym("t0")
    u = ca.MX.sym("u", nu, 2 * steps_per_sample + 1)
    p = ca.MX.sym("p", m.p.numel())
    times = t0 + step * ca.DM(np.arange(steps_per_sample)).T
    stacked = ca.vertcat(u[:, 0:-1:2], u[:, 1::2], u[:, 2::2])
    states = march(x0, times, stacked, ca.repmat(p, 1, steps_per_sample))
    x_end = states[:, -1]
    outputs = ca.Function("outputs", [m.t, m.xs, m.xf, m.u, m.p], [m.outputs])
    # at the left limit of the step, as the FMU reads its outputs
    y = outputs(t0 + (steps_per_sample - 1e-9) * step, x_end[:ns], x_end[ns:], u[:, -1], p)
    return compile_function(ca.Function("reference_sample", [x0, t0, u, p], [x_end, y]))


def _inputs(motion_id: int, times: np.ndarray) -> np.ndarray:
    q, qd, qdd = MOTIONS[motion_id].evaluate(times)
    return np.hstack([q, qd, actuator_torque(q, qd, qdd)])


def _parameter_vector(scenario: Scenario) -> np.ndarray:
    m = _model()
    values = {v.name: v.start for v in m.parameters_meta}
    faults, widths = scenario.fault_vector(), scenario.widths()
    values |= {f"fault_type[{j + 1}]": faults[j] for j in range(N_JOINTS)}
    values |= {f"defect_width[{j + 1}]": widths[j] for j in range(N_JOINTS)}
    values |= {"noise_std": scenario.noise_std, "seed": scenario.seed,
               "sensors.noise_rate": scenario.fs, **scenario.parameters}
    unknown = set(values) - {v.name for v in m.parameters_meta}
    if unknown:
        raise ValueError(f"unknown parameters {sorted(unknown)}")
    return np.array([float(values[v.name]) for v in m.parameters_meta])


def input_order() -> list[str]:
    return [v.name for v in _model().inputs_meta]


def reference_solution(scenario: Scenario, step: float = DEFAULT_STEP_S):
    """Outputs (n+1, n_outputs) at the scenario's output times, and the output names."""
    if not isinstance(scenario.motion, int):
        raise ValueError("the reference solution drives the embedded motions 1 and 2 only")
    m = _model()
    fs = scenario.fs
    steps = int(round(1.0 / (fs * step)))
    if abs(steps * step * fs - 1.0) > 1e-9:
        raise ValueError(f"the output interval must be a multiple of the step {step}")
    stepper = _stepper(steps, step)
    n_samples = int(round(scenario.total_duration() * fs))
    order = [name.split("[")[0] for name in input_order()]
    if order != ["q_ref"] * N_JOINTS + ["qd_ref"] * N_JOINTS + ["tau_ff"] * N_JOINTS:
        raise ValueError(f"unexpected input order {input_order()}")
    p = _parameter_vector(scenario)
    u_start = _inputs(scenario.motion, np.array([0.0]))[0]
    x = np.asarray(ca.Function("x0", [m.u, m.p], [m.initial])(u_start, p)).ravel()
    y0 = ca.Function("y0", [m.t, m.xs, m.xf, m.u, m.p], [m.outputs])(
        0.0, x[: m.xs.numel()], x[m.xs.numel():], u_start, p)
    outputs = [np.asarray(y0).ravel()]
    for k in range(n_samples):
        t0 = k / fs
        stage_times = t0 + np.arange(2 * steps + 1) * (step / 2)
        u = _inputs(scenario.motion, stage_times).T
        x, y = stepper(x, t0, u, p)
        x = np.asarray(x).ravel()
        outputs.append(np.asarray(y).ravel())
    return np.array(outputs), [v.name for v in m.outputs_meta]
