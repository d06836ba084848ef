"""Closed forms for beams beyond the simply supported span, typed from beam theory, never from movosc.

- Frequency roots lambda L of single spans and of two equal continuous spans (Blevins, Formulas for
  Natural Frequency and Mode Shape, 1979, Table 8-1): the characteristic equations are solved here
  by bisection on their own sign changes, one root per known interval.
  * two equal spans, pinned at all three supports: the antisymmetric modes are each span pinned-
    pinned, lambda l = k pi; the symmetric modes are each span pinned-clamped, tan x = tanh x
    (x = 3.9266, 7.0686, 10.2102, ...). Interleaved: pi, 3.9266, 2 pi, 7.0686, ...
  * clamped-free (cantilever): cos x cosh x = -1 (1.8751, 4.6941, 7.8548, ...);
  * clamped-clamped: cos x cosh x = 1 (4.7300, 7.8532, ...).
- Static influence lines of a two-span beam (spans l1, l2, EJ uniform, pinned at z = 0, l1,
  l1 + l2) by Mueller-Breslau / the force method: remove the interior support, the simple beam of
  length L = l1 + l2 deflects d0(x, z) under a unit load at z (Timoshenko & Gere, Mechanics of
  Materials, App. G), the redundant is R_B(z) = d0(l1, z) / d0(l1, l1), and
  M_B(z) = M0(l1; z) - R_B(z) l1 l2 / L, deflection d(x, z) = d0(x, z) - R_B(z) d0(x, l1).
  Units: unit load 1 N downward; R positive upward on the deck; M sagging positive [N m per N];
  deflection positive downward [m per N].
"""

from __future__ import annotations

import math

import numpy as np


def _bisect(f, a: float, b: float, tol: float = 1e-15) -> float:
    fa = f(a)
    for _ in range(200):
        m = 0.5 * (a + b)
        fm = f(m)
        if (fm < 0) == (fa < 0):
            a, fa = m, fm
        else:
            b = m
        if b - a <= tol * b:
            break
    return 0.5 * (a + b)


def _sech(x: float) -> float:
    e = math.exp(-x)
    return 2 * e / (1 + e * e)


def tan_tanh_roots(count: int) -> np.ndarray:
    """Roots x > 0 of tan x = tanh x (pinned-clamped span), one in (k pi, (k + 1/2) pi) for k >= 1."""
    # sin x cosh x - cos x sinh x, divided by cosh x: sin x - cos x tanh x (no overflow)
    f = lambda x: math.sin(x) - math.cos(x) * math.tanh(x)
    return np.array([_bisect(f, k * math.pi + 1e-9, (k + 0.5) * math.pi - 1e-9) for k in range(1, count + 1)])


def cos_cosh_roots(count: int, sign: int) -> np.ndarray:
    """Roots x > 0 of cos x cosh x = sign (sign -1: clamped-free, +1: clamped-clamped)."""
    f = lambda x: math.cos(x) - sign * _sech(x)
    # the roots lie within 0.31 of (k - 1/2) pi (sign -1) or (k + 1/2) pi (sign +1), k >= 1, where cos
    # changes sign and sech x < 0.21: one root per bracket of half-width 0.5
    centre = [(k - 0.5 if sign < 0 else k + 0.5) * math.pi for k in range(1, count + 1)]
    brackets = [(c - 0.5, c + 0.5) for c in centre]
    return np.array([_bisect(f, a, b) for a, b in brackets])


def two_equal_spans_lambda_l(count: int) -> np.ndarray:
    """lambda l of the first `count` modes of two equal pinned spans (l each), increasing."""
    anti = math.pi * np.arange(1, count + 1)
    sym = tan_tanh_roots(count)
    return np.sort(np.concatenate([anti, sym]))[:count]


def _simple_deflection(L: float, EJ: float, x, z) -> np.ndarray:
    """Deflection at x of a simply supported span L under a unit downward load at z [m/N]."""
    x, z = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
    a, b = np.minimum(x, z), np.maximum(x, z)   # Maxwell: d(x, z) = d(z, x)
    # for x <= z (load at z, b_load = L - z): d = (L - z) x (L^2 - (L - z)^2 - x^2) / (6 EJ L)
    return (L - b) * a * (L * L - (L - b) ** 2 - a * a) / (6 * EJ * L)


def two_span_reaction(l1: float, l2: float, z) -> np.ndarray:
    """Interior reaction R_B(z) [N per N], upward, for a unit load at z on spans l1, l2 (EJ uniform)."""
    L = l1 + l2
    return _simple_deflection(L, 1.0, l1, z) / _simple_deflection(L, 1.0, l1, l1)


def two_span_support_moment(l1: float, l2: float, z) -> np.ndarray:
    """Bending moment over the interior support M_B(z) [N m per N], sagging positive (hogging < 0)."""
    L = l1 + l2
    z = np.asarray(z, dtype=float)
    m0 = np.where(z <= l1, z * l2 / L, l1 * (L - z) / L)
    return m0 - two_span_reaction(l1, l2, z) * l1 * l2 / L


def two_span_deflection(l1: float, l2: float, EJ: float, x: float, z) -> np.ndarray:
    """Deflection at x [m per N], downward, under a unit load at z on the two-span beam."""
    L = l1 + l2
    return _simple_deflection(L, EJ, x, z) - two_span_reaction(l1, l2, z) * _simple_deflection(L, EJ, x, l1)


def gram(beam, n: int, per_span: int = 400) -> np.ndarray:
    """integral mu phi_i phi_j dz of a bridge's first n modes by composite 10-point Gauss-Legendre on
    Bridge.mode_values, span by span (independent of the bridge's own quadrature): the identity for
    mass-normalised modes."""
    x, w = np.polynomial.legendre.leggauss(10)
    G = 0.0
    for a, b in zip(beam.joints[:-1], beam.joints[1:]):
        e = np.linspace(a, b, per_span + 1)
        mid, half = (e[1:] + e[:-1]) / 2, np.diff(e) / 2
        z, wz = (mid[:, None] + half[:, None] * x).ravel(), (half[:, None] * w).ravel()
        phi = beam.mode_values(z, n)
        G = G + phi.T @ ((wz * beam.mass_per_length_at(z))[:, None] * phi)
    return G


def simply_supported_mass_fraction(j) -> np.ndarray:
    """Effective mass fraction (int mu phi_j)^2 / int mu of sine mode j: 8 / (pi j)^2 for odd j, 0 for even."""
    j = np.asarray(j, dtype=float)
    return np.where(j % 2 == 1, 8 / (math.pi * j) ** 2, 0.0)
