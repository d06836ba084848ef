"""Exact modes of continuous beams against closed forms, limit cases and an independent FE model."""

import math

import numpy as np
import pytest
from movosc.runtime.model.bridges import Beam
from movosc.runtime.model.bridges import continuous_modes as cm
from movosc.runtime.model.bridges.continuous import ContinuousBeam
from movosc.runtime.model.validation import ScenarioError
from movosc.runtime.studies.verification import fe_beam as fe
from movosc.runtime.studies.verification import truth_bridges as tb

SECTION = dict(density=2500.0, area=1.0, youngs_modulus=35e9, inertia=0.5)
MU, EJ = 2500.0, 35e9 * 0.5
ROOT_TOL = 1e-12   # roots are polished to a few ulps; the closed-form roots are bisected to 1e-15


def lam_l(beam, n, ell):
    """lambda l = (mu omega^2 / EJ)^(1/4) l of the first n modes (uniform section)."""
    return (MU * beam.frequencies(n) ** 2 / EJ) ** 0.25 * ell


def unequal():
    return ContinuousBeam(spans=[20.0, 30.0, 20.0], density=2500.0, area=[1.0, 1.2, 1.0],
                          youngs_modulus=35e9, inertia=[0.5, 0.7, 0.5])


def test_two_equal_spans_lambda_l_is_pi_3_9266_2pi_7_0686():
    beam = ContinuousBeam(spans=[25.0, 25.0], **SECTION)
    assert np.allclose(lam_l(beam, 14, 25.0), tb.two_equal_spans_lambda_l(14), rtol=ROOT_TOL, atol=0)


def test_single_pinned_span_gives_the_modes_of_beam():
    cont = ContinuousBeam(spans=[27.5], **SECTION)
    beam = Beam(27.5, 2500.0, 35e9, 1.0, 0.5)
    assert np.allclose(cont.frequencies(12), beam.frequencies(12), rtol=ROOT_TOL, atol=0)
    z = np.linspace(0.0, 27.5, 23)
    for r in range(3):   # values, slopes, curvatures to round-off of the largest value
        ref = beam.mode_values(z, 12, r)
        assert np.max(abs(cont.mode_values(z, 12, r) - ref)) <= 1e-12 * np.max(abs(ref))


@pytest.mark.parametrize("left,right,truth", [
    ("fixed", "free", lambda n: tb.cos_cosh_roots(n, -1)),
    ("fixed", "fixed", lambda n: tb.cos_cosh_roots(n, +1)),
    ("pinned", "fixed", lambda n: tb.tan_tanh_roots(n)),
])
def test_single_span_end_conditions_match_blevins_roots(left, right, truth):
    beam = ContinuousBeam(spans=[18.0], left=left, right=right, **SECTION)
    assert np.allclose(lam_l(beam, 8, 18.0), truth(8), rtol=ROOT_TOL, atol=0)


def test_modes_are_mass_orthonormal_to_1e10():
    beam = unequal()
    G = tb.gram(beam, 30)
    assert np.max(abs(G - np.eye(30))) <= 1e-10


def test_unequal_spans_converge_to_the_fe_solution_at_fourth_order():
    """Consistent-mass Hermite FE is Rayleigh-Ritz: omega_FE >= omega and the error falls as h^4.

    So the exact roots must lie below both FE solutions, the error ratio between m and 2m elements
    must be ~16, and the exact value must lie within the Richardson estimate (omega_m - omega_2m)/15
    of the fine solution (safety factor 2 for the pre-asymptotic range).
    """
    beam = unequal()
    n = 15
    w = beam.frequencies(n)
    coarse, fine = ([fe.modes(fe.assemble(beam.spans, beam.EJ, beam.mu, beam.restraints(), [m, 3 * m // 2, m]), n)[0]
                     for m in (16, 32)])
    assert np.all(w <= fine * (1 + 1e-13)) and np.all(fine <= coarse * (1 + 1e-13))
    ratio = (coarse - w) / (fine - w)
    assert np.all((ratio > 13) & (ratio < 19)), ratio
    assert np.all(abs(fine - w) <= 2 * (coarse - fine) / 15)


def test_unequal_span_mode_shapes_match_fe_at_the_nodes():
    beam = unequal()
    n, m = 8, 40
    model = fe.assemble(beam.spans, beam.EJ, beam.mu, beam.restraints(), [m, 3 * m // 2, m])
    _, x = fe.modes(model, n)
    z = model.nodes
    exact = beam.mode_values(z, n)
    approx = model.interpolate(x, z)
    approx *= np.sign(np.sum(approx * exact, axis=0))
    # FE eigenvectors converge like the eigenvalue error, (lambda h)^4 ~ 1e-5 for mode 8 on these meshes
    assert np.max(abs(approx - exact)) <= 1e-4 * np.max(abs(exact))


@pytest.mark.parametrize("case", [
    dict(spans=[20.0, 20.0, 20.0, 20.0, 20.0]),                       # a band of five close roots
    dict(spans=[12.0, 35.0, 12.5], bearing_stiffness=[4e8, "rigid"]),
    dict(spans=[30.0, 0.8, 30.0]),                                    # a short span: stiff, nearly clamped joints
    dict(spans=[15.0, 22.0], left="elastic", left_vertical_stiffness=2e8, left_rotational_stiffness=1e9,
         right="free", bearing_stiffness=5e9),
])
def test_no_root_missed_or_duplicated_against_fe(case):
    """Every one of the first 20 roots matches the FE root of the same index (a missed or doubled root
    would shift all later indices) to within the FE error, bounded by Richardson at order 4 from
    meshes of 0.5 m and 0.25 m: |omega - omega_fine| <= 2 (omega_coarse - omega_fine) / 15."""
    beam = ContinuousBeam(**case, **SECTION)
    n = 20
    w = beam.frequencies(n)
    assert np.all(np.diff(w) > 0)
    coarse, fine = (fe.modes(fe.assemble(beam.spans, beam.EJ, beam.mu, beam.restraints(), fe.elements_for(beam.spans, h)), n)[0]
                    for h in (0.5, 0.25))
    assert np.all(abs(fine - w) <= 2 * abs(coarse - fine) / 15 + 1e-9 * w), (w / fine - 1)
    layout = beam._layout()
    for j, wj in enumerate(w, start=1):   # the counting function steps exactly at each root
        assert cm.count_below(layout, wj * (1 - 1e-9)) == j - 1
        assert cm.count_below(layout, wj * (1 + 1e-9)) == j


def test_clamped_interior_support_gives_double_roots_with_orthonormal_modes():
    """Two equal spans clamped at the middle decouple into two pinned-clamped spans: each root twice."""
    beam = ContinuousBeam(spans=[20.0, 20.0], bearing_rotational_stiffness="rigid", **SECTION)
    got = lam_l(beam, 8, 20.0)
    assert np.allclose(got, np.repeat(tb.tan_tanh_roots(4), 2), rtol=ROOT_TOL, atol=0)
    assert np.max(abs(tb.gram(beam, 8) - np.eye(8))) <= 1e-10


def test_interior_bearing_of_zero_stiffness_is_one_long_span():
    beam = ContinuousBeam(spans=[12.0, 21.0], bearing_stiffness=0.0, **SECTION)
    ref = Beam(33.0, 2500.0, 35e9, 1.0, 0.5)
    assert np.allclose(beam.frequencies(10), ref.frequencies(10), rtol=1e-11, atol=0)
    z = np.linspace(0, 33, 17)
    assert np.max(abs(beam.mode_values(z, 10) - ref.mode_values(z, 10))) <= 1e-10 * np.max(abs(ref.mode_values(z, 10)))


def test_stiff_interior_bearing_tends_to_pinned_at_rate_one_over_k():
    """The frequency shift from a rigid bearing is first order in 1/k (the spring's flexibility)."""
    rigid = ContinuousBeam(spans=[20.0, 30.0], **SECTION).frequencies(6)
    k0 = 48 * EJ / 50.0 ** 3                       # the deck's own stiffness scale
    shift = [rigid - ContinuousBeam(spans=[20.0, 30.0], bearing_stiffness=k, **SECTION).frequencies(6)
             for k in (1e4 * k0, 1e5 * k0)]
    assert np.all(shift[0] >= 0) and np.all(shift[1] >= 0)   # a softer bearing only lowers frequencies
    moved = shift[0] > 1e-9 * rigid        # mode 4 (two and three half-sines, phi = 0 at the bearing) stays put
    assert moved.sum() >= 5
    # first order in 1/k; the second-order term (EJ lambda^3 / k) adds a few % by mode 6
    assert np.allclose(shift[0][moved] / shift[1][moved], 10.0, rtol=0.05)
    assert np.max(shift[1] / rigid) < 1e-3


def test_elastic_ends_tend_to_pinned_fixed_and_free():
    """Springs 1e12 times the span's own stiffness EJ / l^3 move omega by ~ (lambda l)^3 / 1e12 < 1e-7."""
    k_big = 1e12 * EJ / 20.0 ** 3
    cases = [(dict(left_vertical_stiffness=k_big, left_rotational_stiffness=0.0), "pinned", 1e-7),
             (dict(left_vertical_stiffness=k_big, left_rotational_stiffness=k_big * 400.0), "fixed", 1e-7),
             (dict(left_vertical_stiffness=0.0, left_rotational_stiffness=0.0), "free", 1e-13)]
    for springs, limit, tol in cases:
        elastic = ContinuousBeam(spans=[20.0], left="elastic", right="fixed", **springs, **SECTION)
        exact = ContinuousBeam(spans=[20.0], left=limit, right="fixed", **SECTION)
        assert np.allclose(elastic.frequencies(6), exact.frequencies(6), rtol=tol, atol=0), limit


def test_antisymmetric_modes_of_two_equal_spans_ignore_the_middle_bearing():
    beam = ContinuousBeam(spans=[25.0, 25.0], bearing_stiffness=3e7, **SECTION)
    got = lam_l(beam, 8, 25.0)
    for k in (1, 2, 3):
        assert np.min(abs(got - k * math.pi)) <= ROOT_TOL * k * math.pi


def test_mode_derivatives_are_consistent_by_finite_differences():
    """Central differences with h = 1e-3 m: truncation (h^2/6) max|phi^(r+3)| ~ 1e-7 relative for these modes."""
    beam = unequal()
    z = np.array([3.3, 19.0, 27.1, 44.4, 61.7])
    h = 1e-3
    for r in range(3):
        fd = (beam.mode_values(z + h, 10, r) - beam.mode_values(z - h, 10, r)) / (2 * h)
        exact = beam.mode_values(z, 10, r + 1)
        assert np.max(abs(fd - exact)) <= 1e-6 * np.max(abs(exact))


def test_moment_and_slope_are_continuous_over_an_interior_support():
    beam = unequal()
    e = 1e-9
    z = np.linspace(0, beam.length, 701)
    for zj in beam.joints[1:-1]:
        for r in (0, 1, 2):
            lft, rgt = beam.mode_values([zj - e], 12, r)[0], beam.mode_values([zj + e], 12, r)[0]
            scale = np.max(abs(beam.mode_values(z, 12, r)))
            if r == 2:   # EJ phi'' (the moment) is continuous, phi'' jumps with EJ
                lft, rgt = beam.bending_stiffness_at([zj - e]) * lft, beam.bending_stiffness_at([zj + e]) * rgt
                scale *= np.max(beam.EJ)
            assert np.max(abs(lft - rgt)) <= 1e-8 * scale


def test_effective_mass_fractions_of_a_single_span_are_8_over_pi2_j2():
    beam = ContinuousBeam(spans=[30.0], **SECTION)
    assert np.allclose(beam.effective_mass_fractions(9), tb.simply_supported_mass_fraction(np.arange(1, 10)),
                       rtol=1e-12, atol=1e-14)


def test_effective_mass_fractions_add_up_to_one():
    """Parseval: the tail after n modes of a pinned deck is O(1/n) (coefficients of 1 fall as 1/j),
    so 1 - sum falls by ~3 from 50 to 150 modes, and the sum never exceeds 1 (Bessel's inequality)."""
    beam = unequal()
    frac = beam.effective_mass_fractions(150)
    tail = 1 - np.cumsum(frac)
    assert tail[-1] >= -1e-12
    assert 2.5 < tail[49] / tail[149] < 3.5


@pytest.mark.parametrize("kwargs", [dict(spans=[20.0], right="free"), dict(spans=[20.0, 10.0], left="free", right="free"),
                                    dict(spans=[20.0, 10.0], left="free", right="free", bearing_stiffness=0.0)])
def test_a_deck_that_is_a_mechanism_is_refused(kwargs):
    with pytest.raises(ScenarioError, match="rigid body"):
        ContinuousBeam(**kwargs, **SECTION)


def test_span_lengths_must_be_positive():
    with pytest.raises(ScenarioError, match=r"bridge\.spans\[2\] = -3.0 m: must be > 0"):
        ContinuousBeam(spans=[20.0, -3.0], **SECTION)
