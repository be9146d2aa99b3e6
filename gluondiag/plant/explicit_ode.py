"""Modelica → pymoca → CasADi → a sorted explicit ODE, split into a slow and a fast part.

pymoca flattens the Modelica model into residual equations r(ẋ, z; t, x, u, p) = 0. They are
sorted into block-lower-triangular form (``Sparsity.btf``) and every block, which must be affine
in its unknowns (no nonlinear algebraic loops), is solved symbolically, giving

    ẋ = f(t, x, u, p),    y = g(t, x, u, p),    x(0) = x0(u(0), p).

The states are then split by time scale. A strongly connected group of states whose Jacobian
depends on parameters only, that no other state depends on, and whose spectral radius at the
default parameters exceeds ``FAST_RATE_RAD_S`` is *fast*: ẋ_f = A(p) x_f + b(t, x_s, u, p),
which the FMU integrates exactly (matrix exponential) at a fine step. Everything else is *slow*
and is integrated by RK4 at a coarse step.
"""

from __future__ import annotations

import fnmatch
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from . import pymoca_compat

FAST_RATE_RAD_S = 5000.0


class ModelError(ValueError):
    """The Modelica model is outside what the exporter compiles."""


@dataclass(frozen=True)
class Variable:
    """One FMU variable: name (arrays expanded, ``acc[1]``), metadata, its position."""

    name: str
    description: str
    unit: str | None
    kind: str  # "Real" or "Integer"
    start: float | None = None
    min: float | None = None
    max: float | None = None


@dataclass
class ExplicitModel:
    """The sorted explicit ODE of a Modelica model, split into slow and fast parts (SX)."""

    name: str
    t: ca.SX
    xs: ca.SX
    xf: ca.SX
    u: ca.SX
    p: ca.SX
    slow_rhs: ca.SX
    fast_matrix: ca.SX
    fast_force: ca.SX
    outputs: ca.SX
    initial: ca.SX
    inputs_meta: list[Variable]
    parameters_meta: list[Variable]
    outputs_meta: list[Variable]
    slow_names: list[str]
    fast_names: list[str]
    experiment: dict[str, float] = field(default_factory=dict)

    def functions(self) -> dict[str, ca.Function]:
        """The model as CasADi functions, as the FMU calls them."""
        t, xs, xf, u, p = self.t, self.xs, self.xf, self.u, self.p
        return {
            "slow_rhs": ca.Function("slow_rhs", [t, xs, u, p], [self.slow_rhs]),
            "fast_force": ca.Function("fast_force", [t, xs, u, p], [self.fast_force]),
            "fast_matrix": ca.Function("fast_matrix", [p], [self.fast_matrix]),
            "outputs": ca.Function("outputs", [t, xs, xf, u, p], [self.outputs]),
            "initial": ca.Function("initial", [u, p], [self.initial]),
        }


def parse_package(package_dir: Path):
    """Parse every .mo file of a Modelica package directory into one pymoca tree."""
    from pymoca import parser

    tree = None
    for root, _dirs, files in sorted(os.walk(package_dir)):
        for name in sorted(fnmatch.filter(files, "*.mo")):
            parsed = parser.parse(Path(root, name).read_text(encoding="utf-8"))
            if parsed is None:
                raise ModelError(f"pymoca could not parse {Path(root, name)}")
            if tree is None:
                tree = parsed
            else:
                tree.extend(parsed)
    if tree is None:
        raise ModelError(f"no Modelica files in {package_dir}")
    return tree


def _experiment(package_dir: Path, model_name: str) -> dict[str, float]:
    source = Path(package_dir, *model_name.split(".")).with_suffix(".mo")
    match = re.search(r"experiment\s*\(([^)]*)\)", source.read_text()) if source.exists() else None
    if not match:
        return {}
    pairs = re.findall(r"(\w+)\s*=\s*([-+0-9.eE]+)", match.group(1))
    return {key: float(value) for key, value in pairs}


def _base_name(name: str) -> str:
    return re.sub(r"\[[^\]]*\]", "", name)


def load(package_dir, model_name: str) -> ExplicitModel:
    """Compile ``model_name`` from the Modelica package in ``package_dir`` to an ExplicitModel."""
    from pymoca import ast
    from pymoca import tree as pymoca_tree
    from pymoca.backends.casadi import api

    pymoca_compat.apply()
    package_dir = Path(package_dir)
    tree = parse_package(package_dir)
    flat = pymoca_tree.flatten(tree, ast.ComponentRef.from_string(model_name))
    symbols = flat.classes[model_name].symbols
    # pymoca's expanded arrays lose their `each unit`: keep the declared one with the comment
    declared = {name: (symbol.comment, getattr(symbol.unit, "value", None))
                for name, symbol in symbols.items()}
    model = api.generate_model(tree, model_name, {"expand_vectors": True})
    return _explicit(model, model_name, declared, _experiment(package_dir, model_name))


def _meta(variable, declared, kind=None, start=None) -> Variable:
    name = str(variable.symbol.name())
    description, declared_unit = declared.get(_base_name(name)) or declared.get(name) or ("", None)
    finite = lambda v: None if v is None or not np.isfinite(v) else float(v)  # noqa: E731
    return Variable(
        name=name,
        description=description,
        unit=getattr(variable, "unit", None) or declared_unit or None,
        kind=kind or ("Integer" if variable.python_type is int else "Real"),
        start=start,
        min=finite(variable.min),
        max=finite(variable.max),
    )


def _explicit(model, name, declared, experiment) -> ExplicitModel:
    mx = lambda variables: [v.symbol for v in variables]  # noqa: E731
    states, ders = mx(model.states), mx(model.der_states)
    algs, inputs = mx(model.alg_states), mx(model.inputs)
    constants, params = mx(model.constants), mx(model.parameters)

    independent = [v for v in model.parameters if _is_number(v.value)]
    dependent = [v for v in model.parameters if not _is_number(v.value)]
    p_sym = ca.SX.sym("p", len(independent))
    t_sym = ca.SX.sym("t")
    x_sym = ca.SX.sym("x", len(states))
    u_sym = ca.SX.sym("u", len(inputs))
    w_sym = ca.SX.sym("w", len(ders) + len(algs))

    constant_values = ca.DM([float(v.value) for v in model.constants])
    param_values = _resolve_parameters(model, independent, dependent, p_sym, constant_values)

    residual = ca.Function(
        "residual", [model.time, ca.vertcat(*ders, *algs), ca.vertcat(*states),
                     ca.vertcat(*inputs), ca.vertcat(*params), ca.vertcat(*constants)],
        [ca.vertcat(*model.equations)],
    ).expand()
    r = residual(t_sym, w_sym, x_sym, u_sym, param_values, constant_values)
    solved = _solve_sorted(r, w_sym, "equations")
    xdot = solved[: len(ders)]
    alg_values = solved[len(ders):]

    alg_names = [str(a.name()) for a in algs]
    output_index = [alg_names.index(o) for o in model.outputs]
    y = ca.vertcat(*[alg_values[i] for i in output_index])

    x0 = _initial_state(model, states, inputs, params, constants, t_sym, x_sym, u_sym,
                        param_values, constant_values)

    fast = _fast_states(xdot, x_sym, p_sym, t_sym, u_sym, independent, x0)
    slow = [i for i in range(len(states)) if i not in fast]
    xs, xf = ca.vertcat(*[x_sym[i] for i in slow]), ca.vertcat(*[x_sym[i] for i in fast])
    xdot_f = ca.vertcat(*[xdot[i] for i in fast])
    a_fast = ca.jacobian(xdot_f, xf)
    b_fast = ca.substitute(xdot_f, xf, ca.DM.zeros(xf.shape))
    state_names = [str(s.name()) for s in states]
    return ExplicitModel(
        name=name, t=t_sym, xs=xs, xf=xf, u=u_sym, p=p_sym,
        slow_rhs=ca.cse(ca.vertcat(*[xdot[i] for i in slow])),
        fast_matrix=ca.densify(a_fast),
        fast_force=ca.cse(b_fast),
        outputs=ca.cse(y),
        initial=ca.vertcat(*[x0[i] for i in slow], *[x0[i] for i in fast]),
        inputs_meta=[_meta(v, declared, start=0.0) for v in model.inputs],
        parameters_meta=[_meta(v, declared, start=float(v.value)) for v in independent],
        outputs_meta=[_meta(v, declared) for v in model.alg_states
                      if str(v.symbol.name()) in model.outputs],
        slow_names=[state_names[i] for i in slow],
        fast_names=[state_names[i] for i in fast],
        experiment=experiment,
    )


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and np.isfinite(value)


def _resolve_parameters(model, independent, dependent, p_sym, constant_values) -> ca.SX:
    """Every parameter, in pymoca's order, as an expression of the independent (tunable) ones."""
    index = {v.symbol.name(): i for i, v in enumerate(independent)}
    placeholders = ca.SX.sym("dependent", len(dependent))
    slot = {v.symbol.name(): k for k, v in enumerate(dependent)}
    names = [v.symbol.name() for v in model.parameters]
    current = ca.vertcat(*[p_sym[index[n]] if n in index else placeholders[slot[n]] for n in names])
    if not dependent:
        return current
    bindings = ca.Function(
        "bindings", [ca.vertcat(*[v.symbol for v in model.parameters]),
                     ca.vertcat(*[v.symbol for v in model.constants])],
        [ca.vertcat(*[ca.MX(v.value) for v in dependent])],
    ).expand()
    for _ in range(len(dependent) + 1):
        if not ca.depends_on(current, placeholders):
            return current
        resolved = bindings(current, constant_values)
        current = ca.vertcat(*[p_sym[index[n]] if n in index else resolved[slot[n]] for n in names])
    raise ModelError("parameter bindings are circular")


def _solve_sorted(r: ca.SX, w: ca.SX, what: str) -> ca.SX:
    """Solve r(w) = 0 for w block by block (BTF order); every block must be affine in its unknowns."""
    if r.numel() != w.numel():
        raise ModelError(f"{what}: {r.numel()} equations for {w.numel()} unknowns")
    sparsity = ca.jacobian_sparsity(r, w)
    nb, rowperm, colperm, rowblock, colblock, _, _ = sparsity.btf()
    order, definitions = [], []
    for b in range(nb):
        rows = rowperm[rowblock[b]:rowblock[b + 1]]
        cols = colperm[colblock[b]:colblock[b + 1]]
        if len(rows) != len(cols):
            raise ModelError(f"{what}: structurally singular block of {len(rows)}x{len(cols)}")
        unknowns = ca.vertcat(*[w[c] for c in cols])
        block = ca.vertcat(*[r[i] for i in rows])
        jac = ca.jacobian(block, unknowns)
        if ca.depends_on(jac, unknowns):
            raise ModelError(f"{what}: nonlinear algebraic loop in {unknowns}")
        rest = ca.substitute(block, unknowns, ca.DM.zeros(unknowns.shape))
        value = -rest / jac if len(cols) == 1 else -ca.solve(jac, rest)
        order.extend(w[c] for c in cols)
        definitions.extend(ca.vertsplit(value))
    _, (solved,) = ca.substitute_inplace(order, definitions, [w], False)
    return solved


def _initial_state(model, states, inputs, params, constants, t_sym, x_sym, u_sym,
                   param_values, constant_values) -> list[ca.SX]:
    """Start value of every state: initial equations (in x, u, p) first, else the start attribute."""
    start = []
    for v in model.states:
        if not _is_number(v.start):
            raise ModelError(f"state {v.symbol.name()}: start must be a number, got {v.start!r}")
        start.append(ca.SX(float(v.start)))
    if not model.initial_equations:
        return start
    equations = ca.Function(
        "initial", [model.time, ca.vertcat(*states), ca.vertcat(*inputs), ca.vertcat(*params),
                    ca.vertcat(*constants)],
        [ca.vertcat(*model.initial_equations)],
    ).expand()
    r0 = equations(t_sym, x_sym, u_sym, param_values, constant_values)
    r0 = ca.substitute(r0, t_sym, ca.SX(0))
    determined = [i for i in range(x_sym.numel()) if ca.depends_on(r0, x_sym[i])]
    unknowns = ca.vertcat(*[x_sym[i] for i in determined])
    free = [i for i in range(x_sym.numel()) if i not in determined]
    r0 = ca.substitute(r0, ca.vertcat(*[x_sym[i] for i in free]),
                       ca.vertcat(*[start[i] for i in free]))
    solved = _solve_sorted(r0, unknowns, "initial equations")
    for k, i in enumerate(determined):
        start[i] = solved[k]
    return start


def _fast_states(xdot, x_sym, p_sym, t_sym, u_sym, independent, x0) -> list[int]:
    """Indices of the fast, linear, one-way-coupled states (see the module docstring)."""
    n = x_sym.numel()
    jac = ca.jacobian(xdot, x_sym)
    pattern = csr_matrix(np.array(ca.DM(jac.sparsity(), 1)).astype(bool).T)  # edge i -> j: ẋ_j uses x_i
    n_groups, group = connected_components(pattern, directed=True, connection="strong")
    p_default = ca.DM([float(v.value) for v in independent])
    x_start = ca.Function("x0", [u_sym, p_sym], [ca.vertcat(*x0)])(ca.DM.zeros(u_sym.shape), p_default)
    jac_value = ca.Function("jacobian_at_start", [t_sym, x_sym, u_sym, p_sym], [jac])(
        0.0, x_start, ca.DM.zeros(u_sym.shape), p_default)
    jac_value = np.array(jac_value)
    depends = np.array(ca.DM(jac.sparsity(), 1)) != 0  # [j, i]: ẋ_j depends on x_i
    fast = []
    for g in range(n_groups):
        members = [i for i in range(n) if group[i] == g]
        block = jac[members, members]
        if ca.depends_on(block, ca.vertcat(t_sym, x_sym, u_sym)):
            continue
        rate = np.abs(np.linalg.eigvals(jac_value[np.ix_(members, members)])).max()
        if rate > FAST_RATE_RAD_S:
            fast.extend(members)
    fast_set = set(fast)
    for j in range(n):
        if j not in fast_set and any(depends[j, i] for i in fast_set):
            raise ModelError(f"slow state {x_sym[j]} depends on fast states: cannot split rates")
    return sorted(fast)
