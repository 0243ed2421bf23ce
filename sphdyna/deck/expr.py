"""Safe arithmetic for *PARAMETER_EXPRESSION: an ast walk, never eval()."""

from __future__ import annotations

import ast
import math
import operator
import re

_BINOPS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
    ast.BitXor: operator.pow,  # decks write a^b; Python would parse it as xor
    ast.Mod: math.fmod,
}
_UNOPS = {ast.UAdd: operator.pos, ast.USub: operator.neg}
FUNCTIONS = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan,
    "asin": math.asin, "acos": math.acos, "atan": math.atan, "atan2": math.atan2,
    "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh,
    "exp": math.exp, "log": math.log, "log10": math.log10, "sqrt": math.sqrt,
    "abs": abs, "min": min, "max": max, "int": lambda v: float(math.trunc(v)),
    "sign": math.copysign, "mod": math.fmod,
}
CONSTANTS = {"pi": math.pi}
_FORTRAN_EXP = re.compile(r"(?<![\w.])(\d+\.?\d*|\.\d+)[dD]([+-]?\d+)")


def evaluate(text: str, lookup) -> float:
    """Evaluate an expression; ``lookup(name)`` returns a parameter's value or raises KeyError."""
    src = text.strip().replace("&", "")
    src = _FORTRAN_EXP.sub(r"\1e\2", src)
    if not src:
        raise ValueError("empty expression")
    try:
        tree = ast.parse(src, mode="eval")
    except SyntaxError:
        raise ValueError(f"cannot parse expression {text.strip()!r}") from None
    return float(_eval(tree.body, lookup))


def _eval(node, lookup):
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
            and not isinstance(node.value, bool):
        return node.value
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        left, right = _eval(node.left, lookup), _eval(node.right, lookup)
        if isinstance(node.op, (ast.Pow, ast.BitXor)) and abs(right) > 1e4:
            raise ValueError("exponent too large")
        try:
            return _BINOPS[type(node.op)](left, right)
        except ZeroDivisionError:
            raise ValueError("division by zero") from None
        except OverflowError:
            raise ValueError("overflow") from None
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNOPS:
        return _UNOPS[type(node.op)](_eval(node.operand, lookup))
    if isinstance(node, ast.Name):
        try:
            value = lookup(node.id)
        except KeyError:
            if node.id.lower() in CONSTANTS:
                return CONSTANTS[node.id.lower()]
            raise ValueError(f"parameter {node.id!r} is not defined (define it before use)") from None
        if isinstance(value, str):
            raise ValueError(f"parameter {node.id!r} is a character parameter")
        return value
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        fn = FUNCTIONS.get(node.func.id.lower())
        if fn is None:
            raise ValueError(f"unknown function {node.func.id!r}")
        args = [_eval(a, lookup) for a in node.args]
        try:
            return fn(*args)
        except (TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{node.func.id}(): {exc}") from None
    raise ValueError(f"unsupported syntax in expression: {ast.unparse(node)!r}")
