"""C code of an ExplicitModel for the FMI wrapper (``fmu/fmi2_cosim.c``): model.c and model.h.

model.c holds the code of these functions (prefixed ``model_``):

* ``precompute(p) -> pc``: the purely parametric parts of the right-hand sides, once per run;
* ``fast_matrix(p) -> Aᵀ`` (so the column-major output reads as row-major A);
* the slow right-hand side in two parts: ``slow_rhs_pre(t, xs, u, p, pc) -> pre``, what reads
  neither x_s nor anything of it (the slip jitter: sums of sines of t), and
  ``slow_rhs(t, xs, u, p, pc, pre)``;
* ``fast_force(t, xs, u, p, pc)`` (its non-zero rows only) and ``initial(u, p)``;
* the outputs in three parts: ``outputs_slow(t, xs, xf, u, p, pc) -> cut``, their costly smooth
  part that reads neither t nor x_f (the rigid body's specific force at the sensors), which the
  wrapper evaluates on the slow grid and interpolates linearly; ``outputs_pre(t, xs, xf, u, p,
  pc, cut) -> pre``, the rest of what does not read x_f (the forces at the output instant), and
  ``outputs(t, xs, xf, u, p, pc, cut, pre)``.

The once-per-run functions are CasADi's code; the per-step ones are ``gated_c``'s, which skips
the work of switched-off impact terms (same operations, same results). The fast force and the
outputs' early part also come as ``*_lanes`` functions that evaluate ``MODEL_FORCE_LANES`` fast
steps and ``MODEL_PRE_LANES`` output instants of a slow segment at once (lane by lane the same
bits).
The per-step functions are marked ``MODEL_WIDE`` (``WIDE_C``): built by gcc on x86-64 Linux
(glibc), each is compiled three times, for the baseline, for AVX2 and for AVX-512, and the loader
picks the widest the processor runs. AVX2 does four doubles per instruction instead of two,
AVX-512 eight (10 % faster than AVX2 on an AMD Zen 5); the clones enable no fused multiply-add (and -std=c99 no contraction), so every version
does the same IEEE operations and gives the same bits. Do not widen them to ``avx2,fma`` or
``arch=haswell``: that changes the bits.

model.h holds the sizes and variable tables the wrapper needs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca

from ..labels import N_JOINTS
from . import gated_c
from .explicit_ode import ExplicitModel, Variable

MOTION_IDS = (1, 2)
TABLE_GROUPS = ("q_ref", "qd_ref", "tau_ff")  # table columns: q, qd, qdd, tau_ff per joint
DEFAULT_SLOW_STEP_S = 1e-3
DEFAULT_FAST_STEP_S = 2e-5
VR_INPUT0, VR_OUTPUT0 = 1000, 2000
UNBOUNDED = 1e300
CASADI_FUNCTIONS = ("model_precompute", "model_fast_matrix", "model_initial")
OUTPUT_FAST_INPUTS = {0, 2}  # t and x_f: the outputs' cut values read neither
CUT_INPUT = 6
XF_INPUT, PRE_INPUT = 2, 7  # the outputs' x_f, and their early values
XS_INPUT, RHS_PRE_INPUT = 1, 5  # the slow right-hand side's x_s, and its time-only values
P_INPUTS = {4, 5}  # p and pc, which every function reads
RHS_P_INPUTS = {3, 4}  # the same inputs of the slow right-hand side
FORCE_LANES = 25  # fast steps per call of the force's lanes function: half a 1 ms segment at 20 us
PRE_LANES = 10  # output instants per call of the outputs' early part: a 1 ms segment at 10 kHz
FORCE_LANE_INPUTS = {0, 1, 2}  # t, x_s and u vary by lane; p and pc are shared
PRE_LANE_INPUTS = {0, 1, 3, CUT_INPUT}  # t, x_s, u and the interpolated cut values
LANE_FUNCTIONS = ("model_fast_force_lanes", "model_outputs_pre_lanes")
WIDE_C = """/* MODEL_WIDE: compiled for the baseline, AVX2 and AVX-512, the widest the processor runs
 * picked at load time (gcc's ifunc, so glibc; math.h came first). Neither clone enables FMA and
 * -std=c99 no contraction: the same IEEE operations, the same bits. -DMODEL_WIDE= builds the
 * baseline alone. */
#ifndef MODEL_WIDE
#if defined(__GNUC__) && __GNUC__ >= 6 && !defined(__clang__) && defined(__x86_64__) \\
    && defined(__linux__) && defined(__GLIBC__)
#define MODEL_WIDE __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define MODEL_WIDE
#endif
#endif
"""


class OutputPrograms(NamedTuple):
    """The outputs' program in three parts (see the module docstring), with the sizes of the
    values passed from one to the next."""

    slow: list
    pre: list
    post: list
    n_cut: int
    n_pre: int


@dataclass(frozen=True)
class ValueReferences:
    """Value references of the FMU's variables, shared by model.h and modelDescription.xml."""

    n_params: int

    @property
    def motion(self) -> int:
        return self.n_params

    @property
    def slow_step(self) -> int:
        return self.n_params + 1

    @property
    def fast_step(self) -> int:
        return self.n_params + 2

    input0 = VR_INPUT0
    output0 = VR_OUTPUT0


def model_functions(model: ExplicitModel) -> list[ca.Function]:
    """The six functions of model.c, with parametric subexpressions hoisted into ``pc``."""
    t, xs, xf, u, p = model.t, model.xs, model.xf, model.u, model.p
    force_rows = fast_force_rows(model)
    force = ca.vertcat(*[model.fast_force[i] for i in force_rows])
    ns, nf = model.slow_rhs.numel(), force.numel()
    joined = ca.vertcat(model.slow_rhs, force, model.outputs)
    expr, symbols, parametric = ca.extract_parametric(joined, p)
    pc = ca.vertcat(*symbols) if symbols else ca.SX.sym("pc", 0)
    parametric = ca.vertcat(*parametric) if parametric else ca.SX(0, 1)
    return [
        ca.Function("model_precompute", [p], [ca.cse(parametric)]),
        ca.Function("model_fast_matrix", [p], [ca.densify(model.fast_matrix.T)]),
        ca.Function("model_slow_rhs", [t, xs, u, p, pc], [ca.cse(expr[:ns])]),
        ca.Function("model_fast_force", [t, xs, u, p, pc], [ca.cse(expr[ns:ns + nf])]),
        ca.Function("model_outputs", [t, xs, xf, u, p, pc], [ca.cse(expr[ns + nf:])]),
        ca.Function("model_initial", [u, p], [ca.densify(model.initial)]),
    ]


def fast_force_rows(model: ExplicitModel) -> list[int]:
    """Rows of b(t, x_s, u, p) that are not identically zero."""
    return [i for i in range(model.fast_force.numel()) if not model.fast_force[i].is_zero()]


def output_programs(functions: list[ca.Function]) -> OutputPrograms:
    """The outputs as ``gated_c.split_slow`` and then ``gated_c.split_inputs`` split them."""
    outputs = next(f for f in functions if f.name() == "model_outputs")
    slow, fast, n_cut = gated_c.split_slow(gated_c.instructions(outputs), OUTPUT_FAST_INPUTS,
                                           CUT_INPUT)
    pre, post, n_pre = gated_c.split_inputs(fast, {XF_INPUT}, P_INPUTS, PRE_INPUT)
    return OutputPrograms(slow, pre, post, n_cut, n_pre)


def slow_rhs_programs(functions: list[ca.Function]):
    """(pre, rest, n_pre) of the slow right-hand side, split at x_s (``gated_c.split_inputs``)."""
    rhs = next(f for f in functions if f.name() == "model_slow_rhs")
    return gated_c.split_inputs(gated_c.instructions(rhs), {XS_INPUT}, RHS_P_INPUTS, RHS_PRE_INPUT)


def model_c(functions: list[ca.Function]) -> str:
    generator = ca.CodeGenerator("model.c", {"with_header": False, "with_export": False,
                                             "casadi_int": "long long int"})
    for f in functions:
        if f.name() in CASADI_FUNCTIONS:
            generator.add(f)
    outputs = output_programs(functions)
    force = gated_c.instructions(next(f for f in functions if f.name() == "model_fast_force"))
    rhs_pre, rhs, _ = slow_rhs_programs(functions)
    per_step = [gated_c.program_c(rhs_pre, "model_slow_rhs_pre"),
                gated_c.program_c(rhs, "model_slow_rhs"),
                gated_c.program_c(force, "model_fast_force"),
                gated_c.program_c(outputs.slow, "model_outputs_slow"),
                gated_c.program_c(outputs.pre, "model_outputs_pre"),
                gated_c.program_c(outputs.post, "model_outputs"),
                gated_c.lanes_c(force, LANE_FUNCTIONS[0], FORCE_LANES, FORCE_LANE_INPUTS),
                gated_c.lanes_c(outputs.pre, LANE_FUNCTIONS[1], PRE_LANES, PRE_LANE_INPUTS)]
    return generator.dump() + "\n" + WIDE_C + "\n".join(f"MODEL_WIDE {code}" for code in per_step)


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _bound(value: float | None, default: float) -> str:
    return repr(float(default if value is None else value))


def input_columns(inputs: list[Variable]) -> list[int]:
    """Table column of each FMU input (q_ref[j] → j-1, qd_ref[j] → 6+j-1, tau_ff[j] → 12+j-1)."""
    columns = []
    for v in inputs:
        group, _, joint = v.name.partition("[")
        if group not in TABLE_GROUPS or not joint.rstrip("]").isdigit():
            raise ValueError(f"input {v.name} has no column in the motion tables")
        columns.append(TABLE_GROUPS.index(group) * N_JOINTS + int(joint.rstrip("]")) - 1)
    return columns


def model_h(model: ExplicitModel, functions: list[ca.Function], guid: str) -> str:
    refs = ValueReferences(len(model.parameters_meta))
    params = model.parameters_meta
    rows = fast_force_rows(model)
    n_pc = functions[0].size1_out(0)
    work = max(f.sz_w() for f in functions)
    iwork = max(f.sz_iw() for f in functions)
    n_arg = max(f.sz_arg() for f in functions)
    n_res = max(f.sz_res() for f in functions)
    table = lambda name, ctype, values: (  # noqa: E731
        f"static const {ctype} {name}[] = {{{', '.join(values) if values else '0'}}};\n")
    outputs = output_programs(functions)
    names = [f.name() for f in functions] + ["model_outputs_slow", "model_outputs_pre",
                                             "model_slow_rhs_pre"]
    declarations = "".join(
        f"int {name}(const double **arg, double **res, long long int *iw, double *w, int mem);\n"
        for name in names) + "".join(
        f"int {name}(const double **arg, double **res);\n" for name in LANE_FUNCTIONS)
    return (
        "/* Generated by gluondiag.plant.codegen from modelica/: do not edit. */\n"
        "#ifndef GLUONDIAG_MODEL_H\n#define GLUONDIAG_MODEL_H\n"
        f"#define MODEL_GUID {_c_string(guid)}\n"
        f"#define N_SLOW {model.xs.numel()}\n#define N_FAST {model.xf.numel()}\n"
        f"#define N_INPUTS {model.u.numel()}\n#define N_OUTPUTS {model.outputs.numel()}\n"
        f"#define N_PARAMS {len(params)}\n#define N_PC {max(n_pc, 1)}\n"
        f"#define N_FAST_FORCE {len(rows)}\n#define N_JOINTS {N_JOINTS}\n"
        f"#define N_CUT {max(outputs.n_cut, 1)}\n#define N_PRE {max(outputs.n_pre, 1)}\n"
        f"#define N_RHS_PRE {max(slow_rhs_programs(functions)[2], 1)}\n"
        f"#define MODEL_FORCE_LANES {FORCE_LANES}\n#define MODEL_PRE_LANES {PRE_LANES}\n" + WIDE_C +
        f"#define FAST_FORCE_USES_INPUTS {int(ca.depends_on(model.fast_force, model.u))}\n"
        f"#define N_MOTIONS {len(MOTION_IDS)}\n#define TABLE_COLS {4 * N_JOINTS}\n"
        f"#define VR_MOTION {refs.motion}\n#define VR_SLOW_STEP {refs.slow_step}\n"
        f"#define VR_FAST_STEP {refs.fast_step}\n"
        f"#define VR_INPUT0 {refs.input0}\n#define VR_OUTPUT0 {refs.output0}\n"
        f"#define DEFAULT_MOTION {MOTION_IDS[0]}\n"
        f"#define DEFAULT_SLOW_STEP {DEFAULT_SLOW_STEP_S!r}\n"
        f"#define DEFAULT_FAST_STEP {DEFAULT_FAST_STEP_S!r}\n"
        f"#define MODEL_WORK {max(work, 1)}\n#define MODEL_IWORK {max(iwork, 1)}\n"
        f"#define MODEL_ARG {max(n_arg, PRE_INPUT + 1)}\n#define MODEL_RES {max(n_res, 1)}\n"
        + table("PARAM_DEFAULT", "double", [repr(float(v.start)) for v in params])
        + table("PARAM_MIN", "double", [_bound(v.min, -UNBOUNDED) for v in params])
        + table("PARAM_MAX", "double", [_bound(v.max, UNBOUNDED) for v in params])
        + table("PARAM_INTEGER", "int", ["1" if v.kind == "Integer" else "0" for v in params])
        + table("PARAM_NAMES", "char *const", [_c_string(v.name) for v in params])
        + table("OUTPUT_NAMES", "char *const", [_c_string(v.name) for v in model.outputs_meta])
        + table("INPUT_COLUMN", "int", [str(c) for c in input_columns(model.inputs_meta)])
        + table("FAST_FORCE_INDEX", "int", [str(r) for r in rows])
        + declarations
        + "#endif\n"
    )
