"""C code of a CasADi SX function that skips the work a switched-off term would multiply by zero.

CasADi evaluates both sides of every ``if_else``; a model of short pulses (``bump`` of a bearing
impact: a Hertz amplitude, a per-impact random spread, the load zone and its rotation, all times
a window that is open 2-5 % of the time) then spends most of its time on terms that end up
multiplied by zero. This emitter writes the same operations in the same order as CasADi's own
code generator (so the results are the same bits), with one change: an operation whose value is
only used where a switch ``c`` (an ``if_else_zero`` condition) is on is evaluated inside
``if (c)``, and a product with a switched-off factor is 0 without evaluating the other factor.

Zero switches propagate through products, negation, squares and sums (a sum is zero unless one
of its terms is: the switches common to both). Conditions that guard work are always evaluated.
The only differences from CasADi's code are the sign of a zero, and a switched-off product with a
non-finite factor, which is 0 here (IEEE arithmetic in CasADi's C would give NaN).
"""

from __future__ import annotations

import math

import casadi as ca

_BINARY = {ca.OP_ADD: "+", ca.OP_SUB: "-", ca.OP_MUL: "*", ca.OP_DIV: "/", ca.OP_LT: "<",
           ca.OP_LE: "<=", ca.OP_EQ: "==", ca.OP_NE: "!=", ca.OP_AND: "&&", ca.OP_OR: "||"}
_CALLS = {ca.OP_SQRT: "sqrt", ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan",
          ca.OP_EXP: "exp", ca.OP_LOG: "log", ca.OP_TANH: "tanh", ca.OP_FLOOR: "floor",
          ca.OP_CEIL: "ceil", ca.OP_FABS: "fabs", ca.OP_ATAN: "atan", ca.OP_ASIN: "asin",
          ca.OP_ACOS: "acos", ca.OP_EXPM1: "expm1", ca.OP_LOG1P: "log1p"}
_CALLS2 = {ca.OP_POW: "pow", ca.OP_CONSTPOW: "pow", ca.OP_ATAN2: "atan2", ca.OP_FMIN: "fmin",
           ca.OP_FMAX: "fmax", ca.OP_HYPOT: "hypot"}
_KEEPS_ZERO = (ca.OP_NEG, ca.OP_SQ)  # f(0) = 0: a switched-off argument gives a zero
_NOT_SMOOTH = {ca.OP_FLOOR, ca.OP_CEIL, ca.OP_LT, ca.OP_LE, ca.OP_EQ, ca.OP_NE, ca.OP_NOT,
               ca.OP_AND, ca.OP_OR, ca.OP_IF_ELSE_ZERO, ca.OP_FABS, ca.OP_SIGN, ca.OP_FMIN,
               ca.OP_FMAX, ca.OP_FMOD, ca.OP_REMAINDER, ca.OP_COPYSIGN}


def _zero_switches(program) -> list[frozenset]:
    """Per instruction: the conditions whose being off makes its value zero."""
    none = frozenset()
    zero: list[frozenset] = []
    for op, args, _, _ in program:
        if op == ca.OP_IF_ELSE_ZERO:
            zero.append(zero[args[1]] | {args[0]})
        elif op == ca.OP_MUL:
            zero.append(zero[args[0]] | zero[args[1]])
        elif op in (ca.OP_ADD, ca.OP_SUB):
            zero.append(zero[args[0]] & zero[args[1]])
        elif op in _KEEPS_ZERO:
            zero.append(zero[args[0]])
        else:
            zero.append(none)
    return zero


def _guards(program, zero) -> list[frozenset | None]:
    """Per instruction: the conditions under which its value is needed (None: never)."""
    guard: list[frozenset | None] = [None] * len(program)

    def need(k: int, conditions: frozenset) -> None:
        guard[k] = conditions if guard[k] is None else guard[k] & conditions

    for k in range(len(program) - 1, -1, -1):
        op, args, _, _ = program[k]
        if op == ca.OP_OUTPUT:
            need(args[0], frozenset())
            continue
        g = guard[k]
        if g is None or op in (ca.OP_INPUT, ca.OP_CONST):
            continue
        if op == ca.OP_IF_ELSE_ZERO:
            need(args[0], frozenset())
            need(args[1], g | {args[0]})
        elif op == ca.OP_MUL:
            for c in zero[args[0]] | zero[args[1]]:
                need(c, frozenset())
            need(args[0], g | zero[args[1]])
            need(args[1], g | zero[args[0]])
        else:
            for a in args:
                need(a, g)
    return guard


def _expression(k: int, program, zero, guard, ref=lambda i: f"a{i}", lanes: bool = False) -> str:
    """C of instruction k; ``ref(i)`` names the value of instruction i. With ``lanes`` the
    logical operators are written without short-circuits, so that lane loops vectorise."""
    op, args, outputs, constant = program[k]
    a = [ref(i) for i in args]
    if op == ca.OP_CONST:
        return _literal(float(constant))
    if op == ca.OP_INPUT:
        return f"arg[{args[0]}][{args[1]}]"
    if op == ca.OP_ASSIGN:
        return a[0]
    if op == ca.OP_NEG:
        return f"(-{a[0]})"
    if op == ca.OP_SQ:
        return f"({a[0]}*{a[0]})"
    if op == ca.OP_NOT:
        return f"(!{a[0]})"
    if op == ca.OP_IF_ELSE_ZERO:
        return f"({a[0]}?{a[1]}:0)"
    if op in _CALLS:
        return f"{_CALLS[op]}({a[0]})"
    if op in _CALLS2:
        return f"{_CALLS2[op]}({a[0]},{a[1]})"
    if lanes and op in (ca.OP_AND, ca.OP_OR):
        return f"(({a[0]}!=0){'&' if op == ca.OP_AND else '|'}({a[1]}!=0))"
    if op in _BINARY:
        text = f"({a[0]}{_BINARY[op]}{a[1]})"
        extra = (zero[args[0]] | zero[args[1]]) - guard[k] if op == ca.OP_MUL else frozenset()
        return f"({_test(extra, ref, lanes)}?{text}:0)" if extra else text
    raise ValueError(f"gated C: operation {op} of CasADi is not supported")


def _literal(value: float) -> str:
    if math.isnan(value):
        return "(0.0/0.0)"
    if math.isinf(value):
        return "(1.0/0.0)" if value > 0 else "(-1.0/0.0)"
    return repr(value)


def _test(conditions: frozenset, ref=lambda i: f"a{i}", lanes: bool = False) -> str:
    if lanes:
        return "(" + "&".join(f"({ref(c)}!=0)" for c in sorted(conditions)) + ")"
    return " && ".join(ref(c) for c in sorted(conditions))


def _schedule(program, guard) -> list[int]:
    """Instructions in an order that keeps each guarded one next to its first use."""
    anchor = list(range(len(program)))
    first_use: dict[int, int] = {}
    for k in range(len(program) - 1, -1, -1):
        if guard[k]:
            anchor[k] = first_use.get(k, k)
        op, args, _, _ = program[k]
        if op not in (ca.OP_INPUT, ca.OP_CONST):
            for a in args:
                first_use[a] = min(first_use.get(a, anchor[k]), anchor[k])
    return sorted(range(len(program)), key=lambda k: (anchor[k], k))


def function_c(f: ca.Function, name: str | None = None) -> str:
    """C of ``f`` with CasADi's calling convention (every argument and result must be given)."""
    return program_c(instructions(f), name or f.name())


def instructions(f: ca.Function) -> list[tuple[int, list[int], list[int], float]]:
    """The program of an SX function: (op, inputs, outputs, constant) per instruction, where the
    inputs of an operation are the indices of the instructions that produced them."""
    if not f.is_a("SXFunction"):
        raise ValueError(f"gated C needs an SX function, got {f.class_name()}")
    producer: dict[int, int] = {}  # work slot -> the instruction that wrote it last
    program = []
    for k in range(f.n_instructions()):
        op, inputs, outputs = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        args = list(inputs) if op in (ca.OP_INPUT, ca.OP_CONST) else [producer[w] for w in inputs]
        program.append((op, args, list(outputs), f.instruction_constant(k)))
        if op != ca.OP_OUTPUT:
            producer[outputs[0]] = k
    return program


def split_slow(program, fast_inputs: set[int], cut_input: int, min_operations: int = 50):
    """Split off the costly smooth part of a program that does not read ``fast_inputs``.

    Returns ``(slow, fast, n_cut)``: ``slow`` computes the ``n_cut`` cut values, the largest smooth
    subexpressions of the other inputs (no floor, comparison or switch in them) that the rest
    reads and that take at least ``min_operations`` operations; ``fast`` is the program with those
    read from input ``cut_input``. Evaluating ``slow`` on a coarse grid and interpolating the cut
    values replaces the costly smooth work (a rigid body's dynamics, say) by an interpolation,
    within the interpolation's error; cheap smooth values stay exact.
    """
    smooth = []
    for op, args, _, _ in program:
        if op == ca.OP_INPUT:
            smooth.append(args[0] not in fast_inputs)
        elif op == ca.OP_CONST:
            smooth.append(True)
        else:
            smooth.append(op not in _NOT_SMOOTH and op != ca.OP_OUTPUT
                          and all(smooth[a] for a in args))
    return _split(program, smooth, cut_input,
                  lambda k: _cone_size(program, k) >= min_operations)


def split_inputs(program, late_inputs: set[int], shared_inputs: set[int], cut_input: int):
    """Split a program into the part that does not read ``late_inputs`` and the rest.

    Returns ``(early, late, n_cut)``: ``early`` computes the ``n_cut`` values that the rest reads
    (results and inputs included, but for ``shared_inputs``, which the rest reads itself);
    ``late`` reads them from input ``cut_input``. The results are the same bits: ``early`` can
    run ahead (at many points at once, say) of the late inputs.
    """
    early = []
    for op, args, _, _ in program:
        if op == ca.OP_INPUT:
            early.append(args[0] not in late_inputs)
        else:
            early.append(op != ca.OP_OUTPUT and all(early[a] for a in args))
    return _split(program, early, cut_input, lambda k: program[k][0] != ca.OP_CONST and not (
        program[k][0] == ca.OP_INPUT and program[k][1][0] in shared_inputs))


def _split(program, early: list[bool], cut_input: int, cut):
    """(early, late, n_cut): the early values k that late instructions read and ``cut(k)``
    accepts, as outputs of the first program and inputs of the second."""
    cuts = set()
    for k, (op, args, _, _) in enumerate(program):
        if op in (ca.OP_INPUT, ca.OP_CONST) or early[k]:
            continue
        cuts.update(a for a in args if early[a])
    cuts = [k for k in sorted(cuts) if cut(k)]
    slot = {k: i for i, k in enumerate(cuts)}
    unused = (ca.OP_CONST, [], [], 0.0)  # in place of an output: the indices must stay
    first = [unused if ins[0] == ca.OP_OUTPUT else ins for ins in program]
    first += [(ca.OP_OUTPUT, [k], [0, i], 0.0) for i, k in enumerate(cuts)]
    second = [(ca.OP_INPUT, [cut_input, slot[k]], [], 0.0) if k in slot else ins
              for k, ins in enumerate(program)]
    return first, second, len(cuts)


def _cone_size(program, k: int) -> int:
    """Operations that go into the value of instruction k."""
    seen, todo = set(), [k]
    while todo:
        i = todo.pop()
        if i in seen or program[i][0] in (ca.OP_INPUT, ca.OP_CONST):
            continue
        seen.add(i)
        todo.extend(program[i][1])
    return len(seen)


def program_c(program, name: str) -> str:
    """C of a program (see ``instructions``) as a function ``name`` of CasADi's signature."""
    zero = _zero_switches(program)
    guard = _guards(program, zero)
    values = [k for k, (op, *_) in enumerate(program) if op != ca.OP_OUTPUT and guard[k] is not None]
    lines = [f"int {name}(const double **arg, double **res, long long int *iw, "
             "double *w, int mem) {", "  (void)iw; (void)w; (void)mem;"]
    lines += [f"  double {', '.join(f'a{k}' for k in values[i:i + 12])};"
              for i in range(0, len(values), 12)]
    order = [k for k in _schedule(program, guard)
             if program[k][0] == ca.OP_OUTPUT or guard[k] is not None]

    def statement(k: int) -> str:
        op, args, outputs, _ = program[k]
        if op == ca.OP_OUTPUT:
            return f"res[{outputs[0]}][{outputs[1]}] = a{args[0]};"
        return f"a{k} = {_expression(k, program, zero, guard)};"

    lines += _guarded_lines(program, guard, order, lambda g: [f"  if ({_test(g)}) {{"], statement)
    lines += ["  return 0;", "}", ""]
    return "\n".join(lines)


def lanes_c(program, name: str, lanes: int, batched: set[int]) -> str:
    """C of a program evaluated at ``lanes`` points at once, as ``int name(arg, res)``.

    Element i of lane l of an input k in ``batched`` (or of a result) is at ``[k][i*lanes + l]``;
    the other inputs are shared by all lanes. Each instruction whose value varies by lane is a
    loop over the lanes, which the compiler vectorises; a guarded block runs where its conditions
    hold in any lane, and its values in the other lanes are never used. Lane by lane the results
    are the bits of ``program_c``'s. Lane values live in slots reused once they are dead, so the
    working set stays small.
    """
    zero = _zero_switches(program)
    guard = _guards(program, zero)
    varies: list[bool] = []
    for op, args, _, _ in program:
        if op == ca.OP_INPUT:
            varies.append(args[0] in batched)
        else:
            varies.append(op != ca.OP_CONST and any(varies[a] for a in args))
    order = [k for k in _schedule(program, guard)
             if program[k][0] == ca.OP_OUTPUT or guard[k] is not None]
    slot = _lane_slots(program, zero, guard, order, varies)

    def ref(i: int) -> str:
        return f"w[{slot[i]}][l]" if varies[i] else f"a{i}"

    scalars = [k for k in order if program[k][0] != ca.OP_OUTPUT and not varies[k]]
    lines = [f"int {name}(const double **arg, double **res) {{",
             f"  double w[{max(slot.values(), default=0) + 1}][{lanes}];", "  int l, on;",
             "  (void)w; (void)l; (void)on;"]
    lines += [f"  double {', '.join(f'a{k}' for k in scalars[i:i + 12])};"
              for i in range(0, len(scalars), 12)]
    loop = f"for (l = 0; l < {lanes}; l++) "

    def opening(g: frozenset) -> list[str]:
        if any(varies[c] for c in g):
            return [f"  on = 0; {loop}on |= {_test(g, ref, lanes=True)};", "  if (on) {"]
        return [f"  if ({_test(g)}) {{"]

    def statement(k: int) -> str:
        op, args, outputs, _ = program[k]
        if op == ca.OP_OUTPUT:
            return f"{loop}res[{outputs[0]}][{outputs[1] * lanes}+l] = {ref(args[0])};"
        if op == ca.OP_INPUT and varies[k]:
            return f"{loop}{ref(k)} = arg[{args[0]}][{args[1] * lanes}+l];"
        if varies[k]:
            return f"{loop}{ref(k)} = {_expression(k, program, zero, guard, ref, lanes=True)};"
        return f"a{k} = {_expression(k, program, zero, guard)};"

    lines += _guarded_lines(program, guard, order, opening, statement)
    lines += ["  return 0;", "}", ""]
    return "\n".join(lines)


def _guarded_lines(program, guard, order, opening, statement) -> list[str]:
    """The C lines of the instructions in ``order``: ``statement(k)`` each, a block of equal
    guards opened by the lines ``opening(guard)`` and closed after its last instruction."""
    lines: list[str] = []
    open_guard = frozenset()
    for k in order:
        g = frozenset() if program[k][0] == ca.OP_OUTPUT else guard[k]
        if g != open_guard:
            if open_guard:
                lines.append("  }")
            if g:
                lines += opening(g)
            open_guard = g
        lines.append(("    " if g else "  ") + statement(k))
    if open_guard:
        lines.append("  }")
    return lines


def _lane_slots(program, zero, guard, order, varies) -> dict[int, int]:
    """A slot per lane-varying value, shared by values whose lives (in ``order``) do not meet."""
    last_use: dict[int, int] = {}
    for position, k in enumerate(order):
        op, args, _, _ = program[k]
        reads = set() if op in (ca.OP_INPUT, ca.OP_CONST) else set(args)
        if op != ca.OP_OUTPUT:
            reads |= guard[k]
        if op == ca.OP_MUL:
            reads |= zero[args[0]] | zero[args[1]]
        for a in reads:
            last_use[a] = position
    slot: dict[int, int] = {}
    free: list[int] = []
    dying: dict[int, list[int]] = {}
    for position, k in enumerate(order):
        if varies[k] and program[k][0] != ca.OP_OUTPUT:
            slot[k] = free.pop() if free else len(set(slot.values()))
            dying.setdefault(max(last_use.get(k, position), position), []).append(k)
        for dead in dying.pop(position, []):
            free.append(slot[dead])
    return slot
