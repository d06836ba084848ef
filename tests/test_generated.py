"""generated/: the loaded CasADi kernels equal the SymPy derivation, and the folder is fresh."""

from __future__ import annotations

import filecmp
import json

import numpy as np
import pytest
import sympy as sp

from movosc import generated
from movosc.symbolic import absolute, beam, export, relative, transformation

L, RHOA, G = 27.5, 2385.0, 9.81
PARAMS = dict(m_v=9840.0, c_v=5.28e4, k_v=7.07e6, l_b=L, rhoA=RHOA, g=G)
# inside the span, both supports, and off the beam on either side
POSITIONS = [3.7, 13.75, 26.0, 0.0, L, -2.61, 31.0]


def _sympy_numeric(expr: sp.Expr, j: int, k: int, z: float, zd: float, zdd: float) -> float:
    """Evaluate a derived block with the sine modes substituted, by SymPy alone (U(0) = 1/2)."""
    vals = {}
    for name, idx in (("j", j), ("k", k)):
        n = sp.Integer(idx)
        x = sp.Symbol("x", real=True)
        phi = beam.sine_mode(n, x)
        vals[sp.Symbol(f"phi_{name}")] = phi.subs(x, z)
        vals[sp.Symbol(f"dphi_{name}")] = sp.diff(phi, x).subs(x, z)
        vals[sp.Symbol(f"ddphi_{name}")] = sp.diff(phi, x, 2).subs(x, z)
        vals[sp.Symbol(f"dphi0_{name}")] = sp.diff(phi, x).subs(x, 0)
        vals[sp.Symbol(f"dphil_{name}")] = sp.diff(phi, x).subs(x, beam.l_b)
    names = {"z": z, "zd": zd, "zdd": zdd, "m_v": PARAMS["m_v"], "c_v": PARAMS["c_v"], "k_v": PARAMS["k_v"],
             "l_b": L, "rhoA": RHOA, "g": G}
    e = sp.sympify(expr).xreplace(vals)
    e = e.xreplace({s: names[s.name] for s in e.free_symbols if s.name in names})
    return float(sp.N(e, 30))


@pytest.fixture(scope="module")
def elements():
    return {"abs": absolute.derive().blocks, "rel": relative.derive().blocks}


@pytest.mark.parametrize("tag", ["abs", "rel"])
@pytest.mark.parametrize("z", POSITIONS)
def test_element_kernel_matches_sympy(elements, tag, z):
    fun = generated.load(f"movosc_{tag}_element")
    zd, zdd = 26.1, -0.8
    for j, k in [(1, 1), (2, 3), (5, 4)]:
        out = fun(j=j, k=k, z=z, zd=zd, zdd=zdd, side=0, **PARAMS)
        for name, expr in elements[tag].items():
            want = _sympy_numeric(expr, j, k, z, zd, zdd)
            got = float(out[name])
            assert got == pytest.approx(want, rel=1e-12, abs=1e-12 * (1 + abs(want))), (tag, name, j, k, z)


def test_one_sided_limits_at_the_supports():
    """side = +1 at z = 0 moving right is the value just inside the span; side = -1 just outside."""
    fun = generated.load("movosc_abs_element")
    eps = 1e-9
    for z, zd in [(0.0, 26.1), (L, -26.1)]:
        inside = z + eps * np.sign(zd)
        outside = z - eps * np.sign(zd)
        for side, ref in ((+1, inside), (-1, outside)):
            a = fun(j=1, k=2, z=z, zd=zd, zdd=0, side=side, **PARAMS)["k_vb"]
            b = fun(j=1, k=2, z=ref, zd=zd, zdd=0, side=0, **PARAMS)["k_vb"]
            assert float(a) == pytest.approx(float(b), rel=1e-6, abs=1e-12)
        half = fun(j=1, k=2, z=z, zd=zd, zdd=0, side=0, **PARAMS)["k_vb"]
        right = fun(j=1, k=2, z=z, zd=zd, zdd=0, side=1, **PARAMS)["k_vb"]
        assert float(half) == pytest.approx(0.5 * float(right), rel=1e-12), "U(0) = 1/2 at the support"


def test_coupling_kernel_factorises_the_element_kernel():
    """Every beam-row block equals -P_j times the force coefficient of column k (rank <= 3)."""
    for tag in ("abs", "rel"):
        el = generated.load(f"movosc_{tag}_element")
        cp = generated.load(f"movosc_{tag}_coupling")
        osc = generated.load(f"movosc_{tag}_oscillator")
        kin = dict(z=9.3, zd=31.0, zdd=0.4, side=0, **PARAMS)
        for j, k in [(1, 1), (2, 5), (4, 3)]:
            e = el(j=j, k=k, **kin)
            cj, ck = cp(k=j, **kin), cp(k=k, **kin)
            o = osc(**kin)
            for mat in ("m", "c", "k"):
                assert float(e[f"{mat}_vb"]) == pytest.approx(float(ck[f"{mat}_vb"]), rel=1e-13, abs=1e-14)
                assert float(e[f"{mat}_bb"]) == pytest.approx(-float(cj["P"]) * float(ck[f"f{mat}_b"]), rel=1e-12, abs=1e-14)
                assert float(e[f"{mat}_bv"]) == pytest.approx(-float(cj["P"]) * float(o[f"f{mat}_v"]), rel=1e-12, abs=1e-14)
            assert float(e["p_b"]) == pytest.approx(float(cj["P"]) * float(o["f_0"]), rel=1e-12)


def test_gamma_kernel_matches_sympy():
    gam = transformation.derive()
    fun = generated.load("movosc_gamma")
    for z in (5.0, 20.0, -1.0):
        out = fun(k=2, z=z, zd=30.0, zdd=0.5, side=0, **PARAMS)
        for name, expr in gam.items():
            want = _sympy_numeric(expr, 2, 2, z, 30.0, 0.5)
            assert float(out[name]) == pytest.approx(want, rel=1e-12, abs=1e-15)


def test_generated_folder_is_fresh(tmp_path):
    """Regenerating reproduces every committed artifact byte for byte."""
    export.write(tmp_path)
    committed = sorted(p.name for p in generated.HERE.iterdir() if p.is_file())
    fresh = sorted(p.name for p in tmp_path.iterdir())
    assert committed == fresh
    match, mismatch, errors = filecmp.cmpfiles(generated.HERE, tmp_path, fresh, shallow=False)
    assert not mismatch and not errors, f"stale artifacts: {mismatch + errors}; run `make generate`"


def test_manifest_records_the_symbolic_sources_and_versions():
    man = generated.manifest()
    assert man["source_sha256"] == export.source_hash() == generated.symbolic_sources_hash()
    assert man["sympy"] == sp.__version__
    import casadi

    assert man["casadi"] == casadi.__version__


def test_catalog_documents_every_input_and_output():
    cat = generated.catalog()
    assert sorted(e["name"] for e in cat) == sorted(generated.names())
    for entry in cat:
        fun = generated.load(entry["name"])
        assert [p["name"] for p in entry["inputs"]] == fun.name_in()
        assert [p["name"] for p in entry["outputs"]] == fun.name_out()
        for p in entry["inputs"] + entry["outputs"]:
            assert p["unit"] and p["meaning"] and p["shape"] == [1, 1]
        assert entry["name"].startswith("movosc_")
    json.dumps(cat)


@pytest.mark.parametrize("tag", ["abs", "rel"])
def test_residual_jacobian_equals_the_element_blocks(tag):
    """CasADi's derivative of the element residual equals the SymPy-extracted blocks (two routes)."""
    jac = generated.load(f"movosc_{tag}_residual_jacobian")
    res = generated.load(f"movosc_{tag}_residual")
    el = generated.load(f"movosc_{tag}_element")
    kin = dict(j=2, k=3, z=11.0, zd=-24.0, zdd=0.7, side=0, **PARAMS)
    d0, dl = 0.37, 0.11
    state = dict(q_v=0.3, q_k=-0.2, qd_v=0.05, qd_k=0.4, qdd_v=-1.2, qdd_k=0.9)
    J = jac(**kin, **state, delta_0=d0, delta_l=dl)
    E = el(**kin)
    for mat, order in (("k", ""), ("c", "d"), ("m", "dd")):
        for row in ("v", "b"):
            for col, x in (("v", f"q{order}_v"), ("b", f"q{order}_k")):
                name = f"{mat}_{row}{col}"
                want = float(E[name])
                for tag_d, dval in (("d0", d0), ("dl", dl)):
                    if f"{name}_{tag_d}" in el.name_out():
                        want += float(E[f"{name}_{tag_d}"]) * dval
                assert float(J[f"dr_{row}_d{x}"]) == pytest.approx(want, rel=1e-12, abs=1e-14), (name, x)
    # residual is linear: r = J x - p
    r = res(**kin, **state, delta_0=d0, delta_l=dl)
    lin = sum(float(J[f"dr_b_d{x}"]) * v for x, v in state.items())
    assert float(r["r_b"]) == pytest.approx(lin - float(E["p_b"]), rel=1e-12)
