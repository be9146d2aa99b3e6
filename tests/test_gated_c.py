"""gated_c: the C of an SX function gives CasADi's bits, skips switched-off work, splits off the
costly smooth part (compiled with gcc and called through ctypes)."""

import ctypes
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

from gluondiag.plant import gated_c

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


def _compiled(tmp_path, code: str, name: str, lanes: bool = False):
    """The C function ``name``: CasADi's signature, or with ``lanes`` (arg, res) only."""
    source, library = tmp_path / f"{name}.c", tmp_path / f"{name}.so"
    source.write_text("#include <math.h>\n" + code)
    subprocess.run(["gcc", "-O3" if lanes else "-O2", "-std=c99", "-shared", "-fPIC", "-o",
                    str(library), str(source), "-lm"], check=True)
    function = getattr(ctypes.CDLL(str(library)), name)
    function.argtypes = [ctypes.c_void_p] * 2 if lanes else [ctypes.c_void_p] * 4 + [ctypes.c_int]
    return function


def _call(function, inputs: list[np.ndarray], n_out: int) -> np.ndarray:
    arrays = [np.ascontiguousarray(x, dtype=float) for x in inputs]
    args = (ctypes.c_void_p * len(arrays))(*[a.ctypes.data for a in arrays])
    out = np.zeros(n_out)
    res = (ctypes.c_void_p * 1)(out.ctypes.data)
    assert function(args, res, None, None, 0) == 0
    return out


def _pulse_model():
    """A pulse train like the bearing's: amplitude x window x gain, plus a background."""
    x = ca.SX.sym("x", 3)  # phase, gain, background
    phase = x[0] - ca.floor(x[0])
    window = ca.if_else(ca.logic_and(phase >= 0, phase < 0.25), 16 * phase**2 * (0.25 - phase), 0)
    amplitude = 1 + 0.1 * ca.sin(37 * ca.floor(x[0])) + ca.sqrt(ca.fabs(x[1]))
    y = ca.vertcat(x[1] * amplitude * window + x[2], -window * amplitude, (x[2] + window) ** 2)
    return ca.Function("pulse", [x], [y]), x


@pytest.mark.parametrize("point", [[3.1, 2.0, 0.5], [3.6, 2.0, 0.5], [0.0, -1.0, 0.0],
                                   [-2.9, 0.3, -4.0], [7.249, 1e-300, 1e300]])
def test_same_bits_as_casadi_with_the_switch_on_and_off(tmp_path, point):
    f, _ = _pulse_model()
    function = _compiled(tmp_path, gated_c.function_c(f, "pulse"), "pulse")
    expected = np.asarray(f(point)).ravel()
    np.testing.assert_array_equal(_call(function, [np.array(point)], 3), expected)


def test_switched_off_work_is_not_done(tmp_path):
    x = ca.SX.sym("x", 2)
    window = ca.if_else(x[0] > 0, x[0], 0)
    f = ca.Function("f", [x], [ca.log(x[1]) * window + 1])  # log(-1) = NaN, times a zero window
    function = _compiled(tmp_path, gated_c.function_c(f, "f"), "f")
    assert _call(function, [np.array([-1.0, -1.0])], 1)[0] == 1.0  # log(-1) is never taken
    assert _call(function, [np.array([2.0, np.e])], 1)[0] == float(f([2.0, np.e]))
    code = gated_c.function_c(f, "f")
    assert code.index("if (") < code.index("log(")  # the log sits inside the switch's block


def test_split_slow_cuts_only_costly_smooth_parts_and_keeps_the_results(tmp_path):
    t, xs = ca.SX.sym("t"), ca.SX.sym("xs", 2)
    heavy = xs[0]
    for k in range(30):  # a costly smooth function of the slow input only
        heavy = ca.sin(heavy + 0.1 * k) * xs[1] + ca.cos(heavy)
    cheap = 2 * xs[1] + 1  # smooth but cheap: stays exact
    rough = ca.floor(xs[0] * 3)  # not smooth: never cut
    f = ca.Function("f", [t, xs], [ca.vertcat(heavy * ca.sin(t), cheap * t, rough + t)])
    slow, fast, n_cut = gated_c.split_slow(gated_c.instructions(f), {0}, cut_input=2)
    assert n_cut == 1
    slow_c = _compiled(tmp_path, gated_c.program_c(slow, "slow"), "slow")
    fast_c = _compiled(tmp_path, gated_c.program_c(fast, "fast"), "fast")
    point = [np.array([0.7]), np.array([0.4, 1.3])]
    cut = _call(slow_c, point, 1)
    assert cut[0] == float(ca.Function("h", [xs], [heavy])(point[1]))
    np.testing.assert_array_equal(_call(fast_c, [*point, cut], 3), np.asarray(f(*point)).ravel())
    assert "sin(a" in gated_c.program_c(fast, "fast")  # sin(t) stays, the heavy loop is gone
    assert gated_c.program_c(fast, "fast").count("cos(") == 0


def test_refuses_mx_functions_and_unsupported_operations():
    x = ca.MX.sym("x")
    with pytest.raises(ValueError, match="SX function"):
        gated_c.function_c(ca.Function("m", [x], [x**2]))
    s = ca.SX.sym("s")
    with pytest.raises(ValueError, match="not supported"):
        gated_c.function_c(ca.Function("e", [s], [ca.erf(s)]))


def test_lanes_give_each_lane_the_bits_of_the_scalar_code(tmp_path):
    f, _ = _pulse_model()
    x, gain = ca.SX.sym("x", 3), ca.SX.sym("gain")  # a shared input beside the lane inputs
    g = ca.Function("g", [x, gain], [f(x) * gain + ca.sin(gain)])
    lanes = 5
    function = _compiled(tmp_path, gated_c.lanes_c(gated_c.instructions(g), "g_lanes", lanes, {0}),
                         "g_lanes", lanes=True)
    # switches on in some lanes and off in others, a NaN-making lane, extreme values
    points = np.array([[3.1, 2.0, 0.5], [3.6, 2.0, 0.5], [0.0, -1.0, 0.0], [-2.9, 0.3, -4.0],
                       [7.249, 1e-300, 1e300]])
    lane_major = np.ascontiguousarray(points.T.ravel())
    shared = np.array([0.75])
    out = np.zeros(3 * lanes)
    args = (ctypes.c_void_p * 2)(lane_major.ctypes.data, shared.ctypes.data)
    assert function(args, (ctypes.c_void_p * 1)(out.ctypes.data)) == 0
    expected = np.array([np.asarray(g(p, shared[0])).ravel() for p in points])
    np.testing.assert_array_equal(out.reshape(3, lanes).T, expected)


def test_lanes_reuse_the_slots_of_dead_values():
    x = ca.SX.sym("x")
    y = x
    for k in range(200):  # a long chain: only a few values are alive at once
        y = ca.sin(y) + 0.01 * k
    code = gated_c.lanes_c(gated_c.instructions(ca.Function("chain", [x], [y])), "c", 4, {0})
    n_slots = int(code.split("double w[")[1].split("]")[0])
    assert n_slots <= 3


def test_split_inputs_runs_the_early_part_ahead_with_the_same_bits(tmp_path):
    early_in, late_in, shared = ca.SX.sym("e", 2), ca.SX.sym("l"), ca.SX.sym("p")
    window = ca.if_else(ca.floor(early_in[0]) > 1, ca.sqrt(early_in[1]) * shared, 0)
    f = ca.Function("f", [early_in, late_in, shared],
                    [ca.vertcat(window * late_in + ca.cos(early_in[0]), early_in[1], shared * 2)])
    early, late, n_cut = gated_c.split_inputs(gated_c.instructions(f), {1}, {2}, cut_input=3)
    assert "arg[1]" not in gated_c.program_c(early, "early")
    assert "arg[0]" not in gated_c.program_c(late, "late")  # all of it comes through the cut
    early_c = _compiled(tmp_path, gated_c.program_c(early, "early"), "early")
    late_c = _compiled(tmp_path, gated_c.program_c(late, "late"), "late")
    for point in ([2.5, 4.0], [0.5, -1.0]):  # window on; off (sqrt(-1) is never taken)
        inputs = [np.array(point), np.array([1.7]), np.array([3.0])]
        cut = _call(early_c, inputs, n_cut)
        np.testing.assert_array_equal(_call(late_c, [*inputs, cut], 3),
                                      np.asarray(f(*inputs)).ravel())
