"""Kinematics of a point moving along the beam: chain rule on z(t), sifting of Dirac products.

Time derivatives are taken in *jet space*: the position z of the oscillator and each degree of
freedom x are plain symbols, each with its chain of derivative symbols (z, ż, z̈, ...). The total
time derivative of an expression F is then

    dF/dt = sum over chains  dF/d(x_k) * x_(k+1)

which is the chain rule behind Eqs. (10), (11b) and the convective operator of Eq. (31). Because
z is a Symbol, d/dz of the window U(z) - U(z - l_b) produces DiracDelta(z) - DiracDelta(z - l_b)
by itself; :func:`sift` then resolves the products delta(z - a) F(z) and delta'(z - a) F(z) with
the support conditions of the mode shapes, so that the impulsive terms of Eqs. (32b)-(33) emerge
from the derivation rather than being typed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class Chain:
    """A quantity and its successive time derivatives, as symbols: (x, x', x'', x''')."""

    symbols: tuple[sp.Symbol, ...]

    @classmethod
    def named(cls, name: str, order: int = 3, **assumptions) -> "Chain":
        dots = ["", "d", "dd", "ddd", "dddd"]
        return cls(tuple(sp.Symbol(f"{name}{dots[k]}", **assumptions) for k in range(order + 1)))

    def __getitem__(self, k: int) -> sp.Symbol:
        return self.symbols[k]


def total_derivative(expr: sp.Expr, chains: list[Chain]) -> sp.Expr:
    """Total time derivative d(expr)/dt along all chains (chain rule, Eqs. 10 and 31)."""
    result = sp.Integer(0)
    for chain in chains:
        for k in range(len(chain.symbols) - 1):
            d = sp.diff(expr, chain[k])
            if d != 0:
                result += d * chain[k + 1]
    return result


def _derivative_free(expr: sp.Expr, z: sp.Symbol) -> sp.Expr:
    """Replace Derivative(f(z), (z, n)) by a fresh function f_dn(z).

    SymPy trap: with l_b a Symbol, substituting z = l_b into Derivative(f(z), z) gives
    Derivative(f(l_b), l_b); a boundary condition f(l_b) = 0 would then wrongly zero the slope.
    """
    repl = {}
    for der in expr.atoms(sp.Derivative):
        (fun,) = [a for a in der.atoms(sp.core.function.AppliedUndef) if a.args == (z,)]
        n = sum(c for v, c in der.variable_count if v == z)
        repl[der] = sp.Function(f"{fun.func.__name__}_d{n}")(z)
    return expr.xreplace(repl)


def evaluate_at(expr: sp.Expr, z: sp.Symbol, a: sp.Expr, boundary: dict) -> sp.Expr:
    """expr at z = a, with derivative atoms protected and the support conditions applied."""
    return _derivative_free(expr, z).subs(z, a).xreplace(boundary)


def sift(expr: sp.Expr, z: sp.Symbol, boundary: dict) -> sp.Expr:
    """Resolve every product delta^(n)(z - a) * F(z), n = 0 or 1, into deltas with constant weights.

        delta(z - a) F(z)  = F(a) delta(z - a)
        delta'(z - a) F(z) = F(a) delta'(z - a) - F'(a) delta(z - a)

    ``boundary`` maps the values at the supports to their known values (phi(0) = phi(l_b) = 0)
    or to named symbols (phi'(0) -> dphi0). Terms without a delta are returned unchanged.
    """
    out = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr)):
        deltas = [f for f in sp.Mul.make_args(term) if isinstance(f, sp.DiracDelta)]
        if not deltas:
            out += term
            continue
        if len(deltas) > 1:
            raise ValueError(f"product of two deltas cannot be sifted: {term}")
        delta = deltas[0]
        arg = delta.args[0]
        order = int(delta.args[1]) if len(delta.args) > 1 else 0
        slope = sp.diff(arg, z)
        if slope not in (1, -1):
            raise ValueError(f"delta argument must be +-(z - a): {arg}")
        (a,) = sp.solve(arg, z)
        rest = term / delta
        # delta^(n)(-(z - a)) = (-1)^n delta^(n)(z - a)
        sign = slope**order
        base = sp.DiracDelta(z - a)
        if order == 0:
            out += evaluate_at(rest, z, a, boundary) * base
        elif order == 1:
            out += sign * (
                evaluate_at(rest, z, a, boundary) * sp.DiracDelta(z - a, 1)
                - evaluate_at(sp.diff(rest, z), z, a, boundary) * base
            )
        else:
            raise ValueError(f"delta derivative of order {order} not expected: {term}")
    return out


def convective_operator(field: sp.Expr, z: Chain, t: sp.Symbol) -> sp.Expr:
    """The convective acceleration operator A[.] of Eq. (31) applied to a field w(z, t).

    Built as the second total time derivative along z = z(t), treating t as a chain of its own
    (dt/dt = 1); the result is d2w/dt2 + 2 z' d2w/dzdt + z'' dw/dz + z'^2 d2w/dz2.
    """
    time = Chain((t, sp.Integer(1)))
    once = total_derivative(field, [z, time])
    return sp.expand(total_derivative(once, [z, time]))
