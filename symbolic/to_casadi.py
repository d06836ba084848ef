"""SymPy -> CasADi SX by a memoised tree walk (unknown node types raise).

Heaviside(x) becomes U(x) with U(0) = 1/2 (Eq. 2), or, when a `side` input is given, the one-sided
limit in time at a support: U(0) = (1 + side * sign(z')) / 2, with side = -1 for t -> t*-,
+1 for t -> t*+ and 0 for the paper's symmetric value. (-1)^j for an integer mode index becomes
1 - 2 fmod(j, 2), exact in floating point (cos(pi j) is not).
"""

from __future__ import annotations

from typing import Callable

import casadi as ca
import sympy as sp

UNARY: dict[type, Callable] = {
    sp.sin: ca.sin,
    sp.cos: ca.cos,
    sp.tan: ca.tan,
    sp.exp: ca.exp,
    sp.log: ca.log,
    sp.Abs: ca.fabs,
    sp.sign: ca.sign,
    sp.tanh: ca.tanh,
    sp.sinh: ca.sinh,
    sp.cosh: ca.cosh,
    sp.asin: ca.asin,
    sp.acos: ca.acos,
    sp.atan: ca.atan,
}


class Converter:
    """Convert SymPy expressions over a fixed set of symbols to CasADi SX."""

    def __init__(self, symbols: dict[sp.Symbol, ca.SX], heaviside: Callable[[ca.SX], ca.SX] | None = None):
        self.symbols = symbols
        self.heaviside = heaviside or (lambda x: ca.if_else(x > 0, 1, ca.if_else(x < 0, 0, 0.5)))
        self.memo: dict[sp.Basic, ca.SX] = {}

    def __call__(self, expr: sp.Basic) -> ca.SX:
        if expr in self.memo:
            return self.memo[expr]
        out = self._convert(expr)
        self.memo[expr] = out
        return out

    def _convert(self, e: sp.Basic) -> ca.SX:
        if isinstance(e, sp.Symbol):
            if e not in self.symbols:
                raise KeyError(f"symbol {e} has no CasADi input")
            return self.symbols[e]
        if e.is_Integer:
            return ca.SX(int(e))
        if e.is_Rational:
            return ca.SX(int(e.p)) / ca.SX(int(e.q))
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            return ca.SX(float(e))
        if isinstance(e, sp.Add):
            terms = [self(a) for a in sp.Add.make_args(e)]
            out = terms[0]
            for t in terms[1:]:
                out = out + t
            return out
        if isinstance(e, sp.Mul):
            factors = [self(a) for a in sp.Mul.make_args(e)]
            out = factors[0]
            for f in factors[1:]:
                out = out * f
            return out
        if isinstance(e, sp.Pow):
            base, expo = e.args
            if base == -1:
                return 1 - 2 * ca.fmod(self(expo), 2)
            if expo.is_Integer or (expo.is_Rational and expo.q == 2):
                return self._power(self(base), expo)
            return ca.power(self(base), self(expo))
        if isinstance(e, sp.Heaviside):
            return self.heaviside(self(e.args[0]))
        if type(e) in UNARY:
            return UNARY[type(e)](self(e.args[0]))
        if isinstance(e, sp.Piecewise):
            out = None
            for val, cond in reversed(e.args):
                v = self(val)
                out = v if out is None else ca.if_else(self._condition(cond), v, out)
            return out
        raise TypeError(f"no CasADi conversion for {type(e).__name__}: {e}")

    @staticmethod
    def _power(b: ca.SX, expo: sp.Rational) -> ca.SX:
        """b^expo for integer and half-integer expo by multiplications and one sqrt (no pow() in C)."""
        n2 = int(expo * 2)                 # expo = n2 / 2
        whole, half = divmod(abs(n2), 2)
        out = ca.sqrt(b) if half else None
        if whole:
            prod = b
            for _ in range(whole - 1):
                prod = prod * b
            out = prod if out is None else out * prod
        if out is None:
            return ca.SX(1)
        return 1 / out if n2 < 0 else out

    def _condition(self, c: sp.Basic) -> ca.SX:
        if c is sp.true:
            return ca.SX(1)
        ops = {sp.StrictGreaterThan: lambda a, b: a > b, sp.GreaterThan: lambda a, b: a >= b,
               sp.StrictLessThan: lambda a, b: a < b, sp.LessThan: lambda a, b: a <= b,
               sp.Eq: lambda a, b: a == b}
        if type(c) in ops:
            return ops[type(c)](self(c.args[0]), self(c.args[1]))
        raise TypeError(f"no CasADi conversion for condition {c}")


def one_sided_heaviside(side: ca.SX, speed: ca.SX) -> Callable[[ca.SX], ca.SX]:
    """U(x) with its value at x = 0 replaced by the one-sided limit in time (see module doc)."""
    return lambda x: ca.if_else(x > 0, 1, ca.if_else(x < 0, 0, 0.5 + 0.5 * side * ca.sign(speed)))
