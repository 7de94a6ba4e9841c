"""Arithmetic expressions of DualSPHysics case files (``#`` attributes and ``<newvarcte>``).

GenCase evaluates attribute values that start with ``#`` and the values of its variable
commands as expressions over the variables defined so far, e.g.
``x="#tank_min_x-(inout_layers+4)*Dp"`` or ``value="#eval(mdbc,2,1)"``.

Supported: numbers, ``true``/``false``, variables (``Dp``, ``PosMin_x`` ... and user ones),
array access ``x[i]`` (the variable named ``x`` followed by the value of ``i``), ``+ - * / ^``,
comparisons ``== != < > <= >=``, logic ``&& || !``, parentheses and the GenCase functions
(``eval``, ``min``, ``max``, ``abs``, ``sqrt``, ``pow``, ``floor``, ``ceil``, ``round``,
``int``, ``float``, ``fmod``, ``fmodr``, ``exp``, ``log``, ``log10``, trigonometric functions in
radians and the ``*dg`` ones in degrees, ``pi()``, ``e()``).

The parser is a small recursive-descent evaluator: no ``eval`` of Python code ever happens.
"""
from __future__ import annotations

import math
import re

__all__ = ["ExprError", "evaluate", "FUNCTIONS"]


class ExprError(ValueError):
    """An expression could not be evaluated; the message says why."""


def _round_half_away(x):
    return math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)


def _fmodr(a, b):
    r = math.fmod(a, b)
    return r + b if r < 0 else r


FUNCTIONS = {
    "eval": (3, lambda c, a, b: a if c != 0 else b),
    "pi": (0, lambda: math.pi),
    "e": (0, lambda: math.e),
    "float": (1, float),
    "int": (1, lambda a: float(int(a))),
    "floor": (1, lambda a: float(math.floor(a))),
    "ceil": (1, lambda a: float(math.ceil(a))),
    "round": (1, lambda a: float(_round_half_away(a))),
    "min": (-2, min),
    "max": (-2, max),
    "abs": (1, abs),
    "fmod": (2, math.fmod),
    "fmodr": (2, _fmodr),
    "sqrt": (1, math.sqrt),
    "exp": (1, math.exp),
    "log": (1, math.log),
    "log10": (1, math.log10),
    "pow": (2, math.pow),
    "sin": (1, math.sin),
    "cos": (1, math.cos),
    "tan": (1, math.tan),
    "sindg": (1, lambda a: math.sin(math.radians(a))),
    "cosdg": (1, lambda a: math.cos(math.radians(a))),
    "tandg": (1, lambda a: math.tan(math.radians(a))),
    "sinh": (1, math.sinh),
    "cosh": (1, math.cosh),
    "tanh": (1, math.tanh),
    "asin": (1, math.asin),
    "acos": (1, math.acos),
    "atan": (1, math.atan),
    "atan2": (2, math.atan2),
}

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>==|!=|<=|>=|&&|\|\||[-+*/^()<>!,\[\]]))"
)


def _tokenize(text: str):
    pos, out = 0, []
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise ExprError(f"unexpected character {text[pos:].strip()[:1]!r} at position {pos + 1}")
        kind = m.lastgroup
        out.append((kind, m.group(kind)))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text, variables):
        self.text = text
        self.toks = _tokenize(text)
        self.i = 0
        self.vars = variables

    def peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else (None, None)

    def take(self, value=None):
        tok = self.peek()
        if tok[0] is None:
            if value is not None:
                raise ExprError(f"expected {value!r} but the expression ends")
            raise ExprError("unexpected end of expression")
        if value is not None and tok[1] != value:
            raise ExprError(f"expected {value!r} but found {tok[1]!r}")
        self.i += 1
        return tok

    def parse(self):
        if not self.toks:
            raise ExprError("empty expression")
        v = self.or_()
        if self.i != len(self.toks):
            raise ExprError(f"unexpected {self.peek()[1]!r}")
        return v

    def or_(self):
        v = self.and_()
        while self.peek()[1] == "||":
            self.take()
            w = self.and_()
            v = 1.0 if (v != 0 or w != 0) else 0.0
        return v

    def and_(self):
        v = self.cmp()
        while self.peek()[1] == "&&":
            self.take()
            w = self.cmp()
            v = 1.0 if (v != 0 and w != 0) else 0.0
        return v

    def cmp(self):
        v = self.add()
        ops = {"==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
               ">": lambda a, b: a > b, "<=": lambda a, b: a <= b, ">=": lambda a, b: a >= b}
        while self.peek()[1] in ops:
            op = self.take()[1]
            w = self.add()
            v = 1.0 if ops[op](v, w) else 0.0
        return v

    def add(self):
        v = self.mul()
        while self.peek()[1] in ("+", "-"):
            op = self.take()[1]
            w = self.mul()
            v = v + w if op == "+" else v - w
        return v

    def mul(self):
        v = self.unary()
        while self.peek()[1] in ("*", "/"):
            op = self.take()[1]
            w = self.unary()
            if op == "*":
                v = v * w
            else:
                if w == 0:
                    raise ExprError("division by zero")
                v = v / w
        return v

    def unary(self):
        tok = self.peek()[1]
        if tok == "-":
            self.take()
            return -self.unary()
        if tok == "+":
            self.take()
            return self.unary()
        if tok == "!":
            self.take()
            return 0.0 if self.unary() != 0 else 1.0
        return self.power()

    def power(self):
        v = self.atom()
        if self.peek()[1] == "^":
            self.take()
            v = math.pow(v, self.unary())
        return v

    def atom(self):
        kind, val = self.take()
        if kind == "num":
            return float(val)
        if val == "(":
            v = self.or_()
            self.take(")")
            return v
        if kind == "name":
            low = val.lower()
            if self.peek()[1] == "(":
                return self.call(val)
            if self.peek()[1] == "[":
                self.take()
                idx = self.or_()
                self.take("]")
                if idx != int(idx):
                    raise ExprError(f"array index of {val!r} is not an integer: {idx}")
                return self.variable(f"{val}{int(idx)}")
            if low == "true":
                return 1.0
            if low == "false":
                return 0.0
            return self.variable(val)
        raise ExprError(f"unexpected {val!r}")

    def variable(self, name):
        if name in self.vars:
            v = self.vars[name]
            if isinstance(v, str):
                raise ExprError(f"variable {name!r} holds text, not a number")
            return float(v)
        near = sorted(k for k in self.vars if k.lower() == name.lower())
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise ExprError(f"undefined variable {name!r}{hint}")

    def call(self, name):
        spec = FUNCTIONS.get(name.lower())
        if spec is None:
            raise ExprError(f"unknown function {name!r} (known: {', '.join(sorted(FUNCTIONS))})")
        self.take("(")
        args = []
        if self.peek()[1] != ")":
            args.append(self.or_())
            while self.peek()[1] == ",":
                self.take()
                args.append(self.or_())
        self.take(")")
        nargs, fn = spec
        if (nargs >= 0 and len(args) != nargs) or (nargs < 0 and len(args) < -nargs):
            want = nargs if nargs >= 0 else f"at least {-nargs}"
            raise ExprError(f"function {name}() takes {want} argument(s), got {len(args)}")
        try:
            return float(fn(*args))
        except (ValueError, OverflowError, ZeroDivisionError) as exc:
            raise ExprError(f"{name}() failed: {exc}") from None


def evaluate(text: str, variables: dict) -> float:
    """Evaluate ``text`` (without its leading ``#``) with ``variables``; raise :class:`ExprError`.

    The result is finite: an overflow anywhere in the expression (``10^400``, ``1e300*1e300``)
    or a ``nan`` is an error, not a value.
    """
    try:
        v = _Parser(text, variables).parse()
    except (OverflowError, ZeroDivisionError) as exc:
        raise ExprError(str(exc)) from None
    if not math.isfinite(v):
        raise ExprError(f"the result {v} is not a finite number")
    return v
