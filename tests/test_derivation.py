"""The SymPy derivation against the paper's equations (typed independently in paper_matrices.py)."""

from __future__ import annotations

import pytest
import sympy as sp

from movosc.symbolic import absolute, beam, relative, transformation
from movosc.symbolic.kinematics import Chain, convective_operator
from movosc.symbolic.system import assemble
from paper_matrices import paper_matrices

N_B, N_V = 2, 2


def _reduce_windows(expr: sp.Expr, n_v: int) -> sp.Expr:
    """Write windows with H0_i = U(z_i), H1_i = U(z_i - l_b) and reduce with H^2 = H, H0 H1 = H1.

    These identities hold off the supports (z_i != 0, l_b); at a support every affected term
    carries phi(z_i) = 0 (EQUATIONS.md, note 6.2).
    """
    l_b = beam.l_b
    H0 = {i: sp.Symbol(f"H0_{i}") for i in range(1, n_v + 1)}
    H1 = {i: sp.Symbol(f"H1_{i}") for i in range(1, n_v + 1)}
    repl = {}
    for i in H0:
        z = sp.Symbol(f"z_{i}", real=True)
        repl[sp.Heaviside(z)] = H0[i]
        repl[sp.Heaviside(z - l_b)] = H1[i]
        repl[sp.Symbol(f"X_{i}")] = H0[i] - H1[i]
    out = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(sp.sympify(expr).xreplace(repl))):
        powers = term.as_powers_dict()
        for i in H0:
            if powers.get(H1[i], 0):
                term = term.subs(H0[i], 1).subs(H1[i] ** powers[H1[i]], H1[i])
            elif powers.get(H0[i], 0):
                term = term.subs(H0[i] ** powers[H0[i]], H0[i])
        out += term
    return sp.expand(out)


def _assert_same(derived: sp.Matrix, typed: sp.Matrix, label: str) -> None:
    assert derived.shape == typed.shape, label
    for r in range(derived.rows):
        for c in range(derived.cols):
            diff = _reduce_windows(derived[r, c] - typed[r, c], N_V)
            assert diff == 0, f"{label}[{r},{c}] differs from the paper: {diff}"


@pytest.fixture(scope="module")
def derived():
    return {"abs": assemble(absolute.derive().blocks, N_B, N_V),
            "rel": assemble(relative.derive().blocks, N_B, N_V)}


@pytest.fixture(scope="module")
def paper():
    return paper_matrices(N_B, N_V)


@pytest.mark.parametrize("form", ["abs", "rel"])
@pytest.mark.parametrize("name", ["m", "c", "k", "p"])
def test_derived_matrices_equal_the_papers_equations(derived, paper, form, name):
    """Eqs. 24-25 (absolute) and 47-48 (relative), 2 modes x 2 oscillators, symbolic positions."""
    _assert_same(derived[form][name], paper[form][name], f"{form}.{name}")


@pytest.mark.parametrize("form", ["abs", "rel"])
@pytest.mark.parametrize("name", ["m", "c", "k", "p"])
def test_unnormalised_matrices_equal_eqs_22_and_46(derived, paper, form, name):
    """D m D with D = Diag(M_v^1/2, I) gives Eqs. 21-22 / 45-46 (and D p the un-normalised load)."""
    D = sp.diag(*[sp.sqrt(sp.Symbol(f"m_{i}", positive=True)) for i in range(1, N_V + 1)], *[1] * N_B)
    mat = D * derived[form][name] if name == "p" else D * derived[form][name] * D
    ref = paper[f"{form}_phys"][name]
    _assert_same(mat.applyfunc(sp.expand), ref, f"{form}_phys.{name}")


def test_interaction_force_equals_eq_18():
    """The derived force coefficients of the absolute formulation rebuild Eq. 18 (with Eq. 13's a, b)."""
    from paper_matrices import force_absolute_eq18
    from movosc.symbolic.system import instance

    el = absolute.derive()
    coef = el.force_coefficients()
    typed, st = force_absolute_eq18(1, N_B)
    rebuilt = instance(coef["f_0"], 1, None, None) + instance(coef["fk_v"], 1, None, None) * st["qv"] \
        + instance(coef["fc_v"], 1, None, None) * st["qvd"]
    for n in range(1, N_B + 1):
        rebuilt += instance(coef["fk_b"], 1, None, n) * st["q"][n - 1] + instance(coef["fc_b"], 1, None, n) * st["qd"][n - 1]
    assert _reduce_windows(rebuilt - typed, N_V) == 0


def test_relative_force_of_eq_42_equals_the_spring_force_on_solutions():
    """Eq. 42 (used in the beam rows) minus Eq. 29 is exactly the oscillator equation (36), divided out."""
    el = relative.derive()
    diff = sp.expand(el.force - el.force_output + sp.sqrt(sp.Symbol("m_v", positive=True)) * el.residual_v)
    assert diff == 0


def test_comparison_catches_a_planted_sign_error(derived):
    """The check above can fail: flipping the sign of L_vb (the extracted Eq. 24b) is detected."""
    wrong = paper_matrices(N_B, N_V, flip_L=True)["abs"]["k"]
    with pytest.raises(AssertionError):
        _assert_same(derived["abs"]["k"], wrong, "abs.k")


def test_absolute_formulation_has_no_impulses():
    blocks = absolute.derive().blocks
    assert not any(name.endswith(("_d0", "_dl")) for name in blocks)


def test_delta_coefficients_match_eq_37c():
    """Oscillator-side Dirac terms: m_v zd^2 [phi'(0) delta(z) - phi'(l_b) delta(z - l_b)], unwindowed."""
    b = relative.derive().blocks
    m, zd = sp.Symbol("m_v", positive=True), sp.Symbol("zd", real=True)
    # normalised row: divided by sqrt(m_v) (Eq. 48)
    assert sp.simplify(b["k_vb_d0"] - sp.sqrt(m) * zd**2 * sp.Symbol("dphi0_k")) == 0
    assert sp.simplify(b["k_vb_dl"] + sp.sqrt(m) * zd**2 * sp.Symbol("dphil_k")) == 0
    assert not b["k_vb_d0"].has(sp.Heaviside), "the oscillator-side delta must not be windowed (errata 8)"


def test_convective_operator_equals_eq_31():
    t = sp.Symbol("t", real=True)
    z = Chain.named("z", order=3, real=True)
    w = sp.Function("w")(z[0], t)
    got = convective_operator(w, z, t)
    zz = z[0]
    expected = (sp.diff(w, t, 2) + 2 * z[1] * sp.diff(w, zz, t) + z[2] * sp.diff(w, zz) + z[1] ** 2 * sp.diff(w, zz, 2))
    assert sp.expand(got - expected) == 0


def test_wheel_acceleration_impulse_emerges_with_factor_one():
    """Eq. 33: the delta(z) term is zd^2 phi_k'(0) q_k (from 2 delta phi' - delta phi'), no 1/2."""
    from movosc.symbolic import wheel

    acc = wheel.wheel_acceleration()
    coef = sp.diff(acc, wheel.D0)
    assert sp.expand(coef - wheel.z[1] ** 2 * sp.Symbol("dphi0_k") * wheel.q_k[0]) == 0
    coef_l = sp.diff(acc, wheel.D1)
    assert sp.expand(coef_l + wheel.z[1] ** 2 * sp.Symbol("dphil_k") * wheel.q_k[0]) == 0


@pytest.mark.parametrize("identity", ["A.7a", "A.7b", "A.7c", "A.7d", "A.9"])
def test_appendix_identities_hold_symbolically(identity):
    res = transformation.identity_residuals(absolute.derive().blocks, relative.derive().blocks, 2, 2)
    assert res[identity].applyfunc(sp.expand) == sp.zeros(*res[identity].shape)


def test_gamma_second_derivative_carries_the_hidden_impulses():
    """A.6b: Gamma'' = -M^-1/2 K~_vb, including its delta parts (which cancel in A.7c)."""
    gam = transformation.derive()
    rel = relative.derive().blocks
    for part in ("", "_d0", "_dl"):
        assert sp.expand(gam[f"ddgamma_vb{part}"] + rel[f"k_vb{part}"]) == 0


def test_sine_modes_are_mass_orthonormal():
    for a, b in [(1, 1), (2, 2), (1, 2), (2, 3), (3, 5)]:
        assert beam.orthonormality(a, b) == (1 if a == b else 0)


def test_sine_mode_properties_match_eqs_6_and_12():
    j = sp.Symbol("j", integer=True, positive=True)
    p = beam.sine_mode_properties(j)
    l, rA, EJ, g = beam.l_b, beam.rhoA, beam.EJ, beam.g
    assert sp.simplify(p["omega2"] - (j * sp.pi / l) ** 4 * EJ / rA) == 0
    mb = rA * l
    for n in (1, 2, 3, 4, 5):
        expected = 2 * g * sp.sqrt(2 * mb) / (n * sp.pi) if n % 2 else 0   # errata item 10
        assert sp.simplify(p["p_static"].subs(j, n) - expected) == 0
    assert sp.simplify(p["dphi0"] - j * sp.pi * sp.sqrt(2 / (rA * l**3))) == 0
    assert sp.simplify(p["dphil"].subs(j, 3) + 3 * sp.pi * sp.sqrt(2 / (rA * l**3))) == 0


def test_point_force_projection_is_the_window_times_the_mode():
    z = sp.Symbol("z", real=True)
    w = beam.point_force_projection(beam.GenericMode(sp.Symbol("j")), z)   # SymPy's integral, rewritten
    assert sp.expand(w - beam.window(z) * sp.Function("phi_j")(z)) == 0
