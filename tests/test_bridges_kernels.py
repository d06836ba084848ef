"""CasADi mode kernels of the new bridges: agree with mode_values, code-generate, compile, differentiate."""

import math
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest
from movosc.runtime.model.bridges import Beam
from movosc.runtime.model.bridges.continuous import ContinuousBeam
from movosc.runtime.model.bridges.imported import ImportedModes

SECTION = dict(density=2500.0, area=1.0, youngs_modulus=35e9, inertia=0.5)
N = 20
REL = 1e-12   # of each mode's largest value: the kernel and mode_values differ only in rounding


def continuous():
    return ContinuousBeam(spans=[20.0, 30.0, 20.0], density=2500.0, area=[1.0, 1.2, 1.0], youngs_modulus=35e9,
                          inertia=[0.5, 0.7, 0.5], left="elastic", left_vertical_stiffness=5e8, bearing_stiffness=[2e9, "rigid"])


def imported():
    src = ContinuousBeam(spans=[20.0, 30.0, 20.0], **SECTION)
    z = np.sort(np.concatenate([np.linspace(0, 70, 241), [0.3, 33.3, 69.1]]))     # non-uniform samples
    return ImportedModes(z, src.mode_values(z, N), src.frequencies(N) / (2 * math.pi), mass_per_length=2500.0,
                         tolerance=0.05)


def points(bridge):
    inner = np.linspace(0, bridge.length, 157)
    return np.concatenate([inner, [20.0, 50.0, 20.0 - 1e-9, 50.0 + 1e-9, -3.0, bridge.length + 4.0]])


def kernel_values(fun, par, z):
    out = fun.map(z.size)(z[None, :], ca.repmat(ca.DM(par), 1, z.size))
    return [np.asarray(o).T for o in out]


def close(bridge, values, z):
    for r, got in enumerate(values):
        ref = bridge.mode_values(z, N, r)
        scale = np.max(abs(bridge.mode_values(np.linspace(0, bridge.length, 301), N, r)), axis=0)
        assert np.all(abs(got - ref) <= REL * scale), (r, np.max(abs(got - ref) / scale))


@pytest.mark.parametrize("make", [continuous, imported])
def test_kernel_agrees_with_mode_values(make):
    bridge = make()
    k = bridge.mode_kernel(N)
    z = points(bridge)
    close(bridge, kernel_values(k.function, k.par, z), z)


@pytest.mark.parametrize("make", [continuous, imported])
def test_kernel_slope_and_curvature_are_its_own_z_derivatives(make):
    """AD of phi(z) through the kernel graph gives dphi, and of dphi gives ddphi (what sensitivities rely on)."""
    bridge = make()
    k = bridge.mode_kernel(N)
    z = ca.SX.sym("z")
    phi, dphi, ddphi = k.function(z, k.par)
    jac = ca.Function("j", [z], [ca.jacobian(phi, z), dphi, ca.jacobian(dphi, z), ddphi])
    for zz in (3.1, 27.7, 60.2):
        a, b, c, d = (np.asarray(x).ravel() for x in jac(zz))
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(abs(b)))
        assert np.allclose(c, d, rtol=1e-12, atol=1e-12 * np.max(abs(d)))


def test_kernel_far_from_the_deck_is_finite():
    for bridge in (continuous(), imported()):
        k = bridge.mode_kernel(N)
        vals = kernel_values(k.function, k.par, np.array([-5e3, -200.0, 270.0, 1e4]))
        assert all(np.all(np.isfinite(v)) for v in vals)


def test_one_graph_serves_every_bridge_of_the_same_structure():
    a = ContinuousBeam(spans=[20.0, 30.0, 20.0], **SECTION).mode_kernel(N)
    b = ContinuousBeam(spans=[15.0, 40.0, 25.0], left="fixed", **SECTION).mode_kernel(N)
    c = ContinuousBeam(spans=[15.0, 40.0], **SECTION).mode_kernel(N)
    assert a.key == b.key != c.key
    assert a.function.serialize() == b.function.serialize()
    assert not np.array_equal(a.par, b.par)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
@pytest.mark.parametrize("make", [continuous, imported])
def test_kernel_compiles_to_c_and_agrees(make, tmp_path):
    """Embedded in an SX function as the compiled step would embed it, generated, gcc -O2, loaded."""
    bridge = make()
    k = bridge.mode_kernel(N)
    z, par = ca.SX.sym("z"), ca.SX.sym("par", k.par.size)
    outer = ca.Function("movosc_test_kernel", [z, par], list(k.function(z, par)))
    cg = ca.CodeGenerator("kernel.c")
    cg.add(outer)
    cg.generate(str(tmp_path) + "/")
    so = tmp_path / "kernel.so"
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", str(tmp_path / "kernel.c"), "-o", str(so), "-lm"], check=True)
    ext = ca.external("movosc_test_kernel", str(so))
    zs = points(bridge)
    close(bridge, kernel_values(ext, k.par, zs), zs)


def test_sine_kernel_of_beam_still_matches_a_single_span():
    """The continuous kernel of one pinned span and Beam's sine kernel give the same numbers."""
    beam, cont = Beam(27.5, 2500.0, 35e9, 1.0, 0.5), ContinuousBeam(spans=[27.5], **SECTION)
    z = np.linspace(0, 27.5, 41)
    kb, kc = beam.mode_kernel(N), cont.mode_kernel(N)
    for a, b in zip(kernel_values(kb.function, kb.par, z), kernel_values(kc.function, kc.par, z)):
        assert np.max(abs(a - b)) <= 1e-11 * np.max(abs(a))


@pytest.mark.parametrize("points", [51, 600])          # kept in the table / evaluated afresh
def test_sine_mode_values_are_the_closed_form_and_a_caller_cannot_spoil_the_table(points):
    b = Beam(27.5, 7850.0, 2.1e11, 0.5, 0.05)
    z = np.linspace(0.0, b.length, points)
    j = np.arange(1, 6)
    amp = math.sqrt(2.0 / (b.mass_per_length * b.length))
    k = j * math.pi / b.length
    truth = (amp * np.sin(np.outer(z, k)), amp * k * np.cos(np.outer(z, k)), -amp * k**2 * np.sin(np.outer(z, k)))
    for d in range(3):
        got = b.mode_values(z, 5, d)
        got[:] = 0.0                                       # a caller writing into its array
        again = b.mode_values(z, 5, d)
        scale = np.abs(truth[d]).max()
        assert np.abs(again - truth[d]).max() <= 1e-13 * scale


@pytest.mark.parametrize("pairs", [1, 7, 64, 65, 4096, 9001])   # exact sizes, padded, several calls
def test_compiled_kernel_maps_are_the_virtual_machine_to_the_bit(pairs):
    from movosc import generated
    from movosc.runtime.engines import kernel_maps

    rng = np.random.default_rng(pairs)
    j = rng.integers(1, 60, pairs).astype(float)
    z = rng.uniform(-3.0, 30.0, pairs)
    args = [j, z, np.full(pairs, 27.5), np.full(pairs, 1.2e4)]
    got = kernel_maps.evaluate("movosc_mode_shape", args)
    vm = generated.mapped("movosc_mode_shape", pairs)(j=j, z=z, l_b=27.5, rhoA=1.2e4)
    for name, values in zip(("phi", "dphi", "ddphi"), got):
        assert values.shape == (pairs,)
        assert np.array_equal(values, np.asarray(vm[name]).ravel()), name


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_kernel_maps_without_a_compiler_use_the_virtual_machine(monkeypatch, tmp_path):
    from movosc.runtime.engines import kernel_maps

    monkeypatch.setenv("MOVOSC_CC", "none")
    monkeypatch.setenv("MOVOSC_CACHE_DIR", str(tmp_path))
    assert not kernel_maps.library("movosc_mode_shape").native
    phi, _, _ = kernel_maps.evaluate("movosc_mode_shape", [np.array([1.0, 2.0]), np.array([5.0, 5.0]),
                                                           np.full(2, 10.0), np.full(2, 1.0)])
    amp = math.sqrt(2.0 / 10.0)
    assert np.allclose(phi, amp * np.sin(np.array([1.0, 2.0]) * math.pi * 0.5), rtol=0, atol=1e-15)
