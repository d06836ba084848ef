"""Export the derived equations to generated/: CasADi Functions, C source, manifest, readable Markdown.

Run as ``python -m movosc.symbolic.export [OUTDIR]`` (``make generate``). The output is a pure
function of the symbolic sources and the pinned SymPy/CasADi versions, byte for byte.

Kernels are exported per oscillator and per mode (or per pair of modes), never unrolled over the
numbers of modes or oscillators: the runtime composes them for any n_b and n_v.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import sympy as sp

from . import absolute, relative, transformation
from .beam import sine_mode_properties, sine_point_values, window
from .to_casadi import Converter, one_sided_heaviside
from .wheel import at_point, z

PREFIX = "movosc_"
SYMBOLIC_DIR = Path(__file__).resolve().parent
TEMPLATE = SYMBOLIC_DIR / "generated_init.py.txt"

# name: (SymPy symbol or None, unit, meaning)
INPUTS: dict[str, tuple[str, str]] = {
    "j": ("-", "test (row) mode index, 1-based, integer valued"),
    "k": ("-", "trial (column) mode index, 1-based, integer valued"),
    "z": ("m", "oscillator position from the left support"),
    "zd": ("m/s", "oscillator speed dz/dt (positive towards +z)"),
    "zdd": ("m/s^2", "oscillator acceleration d2z/dt2"),
    "side": ("-", "value of U(0) at a support: -1 left limit in time, +1 right limit, 0 the paper's U(0)=1/2"),
    "m_v": ("kg", "oscillator mass"),
    "c_v": ("N s/m", "oscillator viscous damping"),
    "k_v": ("N/m", "oscillator spring stiffness"),
    "l_b": ("m", "beam span"),
    "rhoA": ("kg/m", "beam mass per unit length rho_b A_b"),
    "EJ": ("N m^2", "beam bending stiffness E_b J_b"),
    "zeta_b": ("-", "beam modal damping ratio (all modes)"),
    "g": ("m/s^2", "acceleration of gravity"),
    "q_v": ("kg^1/2 m", "normalised oscillator coordinate sqrt(m_v) u (absolute or relative)"),
    "qd_v": ("kg^1/2 m/s", "its time derivative"),
    "qdd_v": ("kg^1/2 m/s^2", "its second time derivative"),
    "q_k": ("kg^1/2 m", "modal coordinate of beam mode k"),
    "qd_k": ("kg^1/2 m/s", "its time derivative"),
    "qdd_k": ("kg^1/2 m/s^2", "its second time derivative"),
    "delta_0": ("1/m", "value of delta(z) at the oscillator (0 to drop the impulse; a Gaussian, Eq. 51)"),
    "delta_l": ("1/m", "value of delta(z - l_b) at the oscillator"),
}
STATE = ("q_v", "q_k", "qd_v", "qd_k", "qdd_v", "qdd_k")
UNITS = {"k": "1/s^2", "c": "1/s", "m": "-"}


@dataclass
class Kernel:
    name: str
    doc: str
    inputs: list[str]
    outputs: dict[str, sp.Expr]
    units: dict[str, str]
    meaning: dict[str, str]
    jacobian: bool = False   # export d(outputs)/d(state) instead of the outputs


def _residual_kernels(tag: str, el, common: list[str]) -> list[Kernel]:
    """Element residual rows (Eqs. 23 / 47 for one oscillator and one trial mode) and their Jacobian."""
    from .wheel import D0, D1, q_k

    names = {**dict(zip(el.osc.symbols, ("q_v", "qd_v", "qdd_v"))), **dict(zip(q_k.symbols, ("q_k", "qd_k", "qdd_k"))),
             D0: "delta_0", D1: "delta_l"}
    ren = {s: sp.Symbol(n) for s, n in names.items()}
    rows = {"r_v": at_point(el.residual_v.xreplace(ren)), "r_b": at_point(el.residual_b.xreplace(ren))}
    inputs = ["j", "k", *common, *STATE, "delta_0", "delta_l"]
    unit = {"r_v": "kg^1/2 m/s^2", "r_b": "kg^1/2 m/s^2"}
    mean = {"r_v": "oscillator-row residual (normalised) with beam mode k as the only mode",
            "r_b": "this oscillator's share of the residual of beam row j (its modal force, Eq. 5, on the left)"}
    jac_units = {f"d{r}_d{x}": f"{unit[r]} per [{INPUTS[x][0]}]" for r in rows for x in STATE}
    jac_mean = {f"d{r}_d{x}": f"d {r} / d {x}" for r in rows for x in STATE}
    return [
        Kernel(f"{tag}_residual", f"Element residual of the {el.formulation} formulation: the rows of one oscillator "
               "coupled to trial mode k (test mode j for the beam row); zero on a solution.", inputs, rows, unit, mean),
        Kernel(f"{tag}_residual_jacobian", f"Jacobian of {PREFIX}{tag}_residual with respect to the state "
               f"({', '.join(STATE)}): the element's stiffness, damping and mass entries as CasADi derivatives.",
               inputs, rows, jac_units, jac_mean, jacobian=True),
    ]


def _block_meaning(name: str, formulation: str) -> tuple[str, str]:
    """Unit and meaning of an element block name such as k_vb_d0 or p_b."""
    parts = name.split("_")
    if parts[0] == "p":
        row = "oscillator row" if parts[1] == "v" else "beam row j"
        return "kg^1/2 m/s^2", f"load of the {row} (normalised, Eq. {'23' if formulation == 'absolute' else '47'})"
    mat, rc = parts[0], parts[1]
    tag = parts[2] if len(parts) > 2 else None
    rows = {"v": "oscillator row", "b": "beam row j"}
    cols = {"v": "oscillator dof", "b": "beam mode k"}
    eq = "24" if formulation == "absolute" else "48"
    what = f"normalised {mat}-matrix entry, {rows[rc[0]]} x {cols[rc[1]]} (Eq. {eq})"
    unit = UNITS[mat]
    if tag:
        where = "delta(z)" if tag == "d0" else "delta(z - l_b)"
        what = f"coefficient of {where} in the {what}"
        unit = f"{unit} m"
    return unit, what


def _force_meaning(name: str) -> tuple[str, str]:
    base = name.removeprefix("o_")
    if base == "f_0":
        return "N", "constant part of the interaction force"
    parts = base.split("_")
    order = {"fk": "q", "fc": "dq/dt", "fm": "d2q/dt2"}[parts[0]]
    col = "the oscillator dof" if parts[1] == "v" else "beam mode k"
    unit = {"fk": "kg^1/2/s^2", "fc": "kg^1/2/s", "fm": "kg^1/2"}[parts[0]]
    what = f"coefficient of {order} of {col} in the interaction force"
    if len(parts) > 2:
        what = f"delta({'z' if parts[2] == 'd0' else 'z - l_b'}) part of the {what}"
        unit += " m"
    return unit, what


def _describe(names, blocks: dict, formulation: str) -> tuple[dict[str, str], dict[str, str]]:
    """Units and meanings of element-block, force-coefficient and output-force names."""
    units, meaning = {}, {}
    for n in names:
        u, w = _block_meaning(n, formulation) if n in blocks else _force_meaning(n)
        if n.startswith("o_"):
            w = "output force (Eq. 50 / 29): " + w
        units[n], meaning[n] = u, w
    return units, meaning


def _beam_kernels() -> list[Kernel]:
    j = sp.Symbol("j", integer=True, positive=True)
    return [
        Kernel("beam_mode", "Modal properties of the simply supported beam's mode j (Eqs. 6, 12; sine modes).",
               ["j", "l_b", "rhoA", "EJ", "zeta_b", "g"], sine_mode_properties(j),
               {"omega2": "1/s^2", "xi": "1/s", "p_static": "kg^1/2 m/s^2", "dphi0": "kg^-1/2/m", "dphil": "kg^-1/2/m"},
               {"omega2": "squared circular frequency omega_j^2 (Eq. 6d)",
                "xi": "modal damping 2 zeta_b omega_j (Eq. 6b)",
                "p_static": "modal self-weight load of rho_b A_b g (Eq. 6c)",
                "dphi0": "mode slope at z = 0 (Eq. 12)", "dphil": "mode slope at z = l_b (Eq. 12)"}),
        Kernel("mode_shape", "Sine mode j and its first two z-derivatives at z, not windowed (Eqs. 4b, 12, 38).",
               ["j", "z", "l_b", "rhoA"], sine_point_values(j, z[0]),
               {"phi": "kg^-1/2", "dphi": "kg^-1/2/m", "ddphi": "kg^-1/2/m^2"},
               {"phi": "phi_j(z)", "dphi": "phi_j'(z)", "ddphi": "phi_j''(z)"}),
    ]


def _formulation_kernels(tag: str, el, eqs: str, common: list[str]) -> list[Kernel]:
    """Element, per-mode coupling, oscillator-only and residual kernels of one formulation."""
    blocks = el.blocks
    forces = el.mode_coupling()                       # raises unless beam rows factor as -P_j x force
    spring = {f"o_{n}": v for n, v in el.force_coefficients(el.force_output).items()}
    column = lambda d: {n: v for n, v in d.items() if n.removeprefix("o_").split("_")[1] == "b"}  # noqa: E731
    own = lambda d: {n: v for n, v in d.items() if n.removeprefix("o_").split("_")[1] in ("v", "0")}  # noqa: E731

    units, meaning = _describe(blocks, blocks, el.formulation)
    element = Kernel(f"{tag}_element", f"One oscillator's contribution to the normalised {el.formulation} matrices, "
                     f"modes (j, k) ({eqs}); delta parts separate.", ["j", "k", *common], blocks, units, meaning)

    coupling = {"P": window(z[0]) * sp.Symbol("phi_k"), **{n: v for n, v in blocks.items() if n.split("_")[1] == "vb"},
                **column(forces), **column(spring)}
    units, meaning = _describe([n for n in coupling if n != "P"], blocks, el.formulation)
    units["P"] = "kg^-1/2"
    meaning["P"] = "projection weight chi_b(z) phi_k(z) of a point force on mode k (Eq. 5); also u_w = P q_k"
    per_mode = Kernel(f"{tag}_coupling", f"Per-mode coupling of one oscillator ({el.formulation}): oscillator-row "
                      "entries of column k and force coefficients; every beam-row block equals -P_j x the force "
                      "coefficient (rank <= 3).", ["k", *common], dict(sorted(coupling.items())), units, meaning)

    scalars = {**{n: v for n, v in blocks.items() if n.split("_")[1] == "vv" or n == "p_v"}, **own(forces), **own(spring)}
    units, meaning = _describe(scalars, blocks, el.formulation)
    oscillator = Kernel(f"{tag}_oscillator", f"Oscillator-only entries ({el.formulation}): own diagonal, load, "
                        "force coefficients.", common, dict(sorted(scalars.items())), units, meaning)
    return [element, per_mode, oscillator, *_residual_kernels(tag, el, common)]


def kernels() -> list[Kernel]:
    """Every exported kernel, derived afresh."""
    common = ["z", "zd", "zdd", "side", "m_v", "c_v", "k_v", "l_b", "rhoA", "g"]
    out = _beam_kernels()
    out += _formulation_kernels("abs", absolute.derive(), "Eqs. 23-24", common)
    out += _formulation_kernels("rel", relative.derive(), "Eqs. 47-48", common)
    gam = transformation.derive()
    gunits = {"gamma_vb": "-", "dgamma_vb": "1/s", "ddgamma_vb": "1/s^2", "ddgamma_vb_d0": "m/s^2",
              "ddgamma_vb_dl": "m/s^2", "offset_v": "kg^1/2 m"}
    gmean = {"gamma_vb": "Gamma entry, oscillator row x beam mode k (A.4a)", "dgamma_vb": "dGamma/dt entry (A.6a)",
             "ddgamma_vb": "regular part of d2Gamma/dt2 (A.6b)", "ddgamma_vb_d0": "delta(z) part of d2Gamma/dt2",
             "ddgamma_vb_dl": "delta(z - l_b) part of d2Gamma/dt2",
             "offset_v": "static offset sqrt(m_v) m_v g / k_v of the relative coordinate (A.3)"}
    out.append(Kernel("gamma", "Transformation absolute -> relative normalised coordinates (A.3-A.6), per mode k.",
                      ["k", *common], gam, gunits, gmean))
    return out


def _casadi_function(kernel: Kernel) -> ca.Function:
    """Convert one kernel: sine modes substituted, Heaviside one-sided via `side`, CSE applied."""
    inputs = {n: ca.SX.sym(n) for n in kernel.inputs}
    # SymPy symbols carry assumptions; map by name so any assumption set matches.
    by_name = {n: inputs[n] for n in kernel.inputs}
    side = inputs.get("side", ca.SX(0))
    speed = inputs.get("zd", ca.SX(0))
    conv = Converter({}, one_sided_heaviside(side, speed))
    subs = {}
    for idx in ("j", "k"):
        if idx not in inputs:
            continue
        isym = sp.Symbol(idx, integer=True, positive=True)
        for key, val in sine_point_values(isym, z[0]).items():
            subs[sp.Symbol(f"{key}_{idx}")] = val
        props = sine_mode_properties(isym)
        subs[sp.Symbol(f"dphi0_{idx}")] = props["dphi0"]
        subs[sp.Symbol(f"dphil_{idx}")] = props["dphil"]
    outs = []
    for name, expr in kernel.outputs.items():
        e = sp.sympify(expr).xreplace(subs)
        conv.symbols = {s: by_name[s.name] for s in e.free_symbols if s.name in by_name}
        missing = [s for s in e.free_symbols if s.name not in by_name]
        if missing:
            raise KeyError(f"{kernel.name}.{name}: symbols {missing} are not inputs")
        outs.append(conv(e))
    out_names = list(kernel.outputs)
    if kernel.jacobian:
        outs = [ca.jacobian(o, inputs[x]) for o in outs for x in STATE]
        out_names = list(kernel.units)
    outs = ca.cse(outs)
    return ca.Function(PREFIX + kernel.name, [inputs[n] for n in kernel.inputs], outs,
                       kernel.inputs, out_names)


def _latex(expr: sp.Expr) -> str:
    chi = sp.Symbol(r"\chi_b")
    e = sp.factor(sp.sympify(expr)).subs(window(z[0]), chi).subs(-window(z[0]), -chi)
    names = {}
    for s in e.free_symbols:
        n = s.name
        for pre, tex in (("ddphi_", r"\phi''_{%s}"), ("dphi0_", r"\phi'_{%s}(0)"), ("dphil_", r"\phi'_{%s}(l_b)"),
                         ("dphi_", r"\phi'_{%s}"), ("phi_", r"\phi_{%s}")):
            if n.startswith(pre):
                names[s] = tex % n[len(pre):]
                break
        else:
            names[s] = {"zd": r"\dot z", "zdd": r"\ddot z", "m_v": "m_v", "c_v": "c_v", "k_v": "k_v",
                        "rhoA": r"\rho_b A_b", "EJ": "E_b J_b", "zeta_b": r"\zeta_b", "l_b": "l_b"}.get(n, sp.latex(s))
    return sp.latex(e, symbol_names=names)


def derived_markdown(ks: list[Kernel]) -> str:
    lines = ["# Derived equations (written by `make generate`; do not edit)", "",
             "Normalised coordinates as in the paper: oscillator dof q_v = sqrt(m_v) u. chi_b is the window of Eq. (2);",
             "phi_j is the test mode, phi_k the trial mode, both at the oscillator position z unless an argument is shown.",
             "delta parts (`_d0`, `_dl`) multiply delta(z) and delta(z - l_b).", ""]
    for kern in ks:
        lines += [f"## `{PREFIX}{kern.name}`", "", kern.doc, ""]
        if kern.jacobian:
            lines += ["(Derivatives of the residual above, taken by CasADi.)", ""]
            continue
        for name, expr in kern.outputs.items():
            lines.append(f"- `{name}` [{kern.units[name]}] — {kern.meaning[name]}:  $${_latex(expr)}$$")
        lines.append("")
    return "\n".join(lines) + "\n"


def source_hash() -> str:
    """sha256 over the symbolic sources (file names and contents, sorted); see generated.symbolic_sources_hash."""
    h = hashlib.sha256()
    for path in sorted(SYMBOLIC_DIR.glob("*.py")) + [TEMPLATE]:
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def write(outdir: Path) -> dict:
    """Regenerate every artifact into outdir; returns the manifest."""
    outdir.mkdir(parents=True, exist_ok=True)
    ks = kernels()
    functions = [_casadi_function(k) for k in ks]
    files: dict[str, bytes] = {}
    catalog = []
    for kern, fun in zip(ks, functions):
        files[f"{fun.name()}.casadi"] = fun.serialize().encode()
        catalog.append({
            "name": fun.name(), "doc": kern.doc,
            "inputs": [{"name": n, "shape": [1, 1], "unit": INPUTS[n][0], "meaning": INPUTS[n][1]} for n in kern.inputs],
            "outputs": [{"name": n, "shape": [1, 1], "unit": kern.units[n], "meaning": kern.meaning[n]}
                        for n in fun.name_out()],
        })
    gen = ca.CodeGenerator("movosc_kernels.c", {"with_header": True})
    for fun in functions:
        gen.add(fun)
    c_src, h_src = _codegen_text(gen)
    files["movosc_kernels.c"] = c_src.encode()
    files["movosc_kernels.h"] = h_src.encode()
    files["catalog.json"] = (json.dumps(catalog, indent=1) + "\n").encode()
    files["DERIVED.md"] = derived_markdown(ks).encode()
    files["__init__.py"] = TEMPLATE.read_bytes()
    manifest = {
        "source_sha256": source_hash(),
        "sympy": sp.__version__,
        "casadi": ca.__version__,
        "files": {n: hashlib.sha256(b).hexdigest() for n, b in sorted(files.items())},
    }
    files["manifest.json"] = (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode()
    for name, data in files.items():
        (outdir / name).write_bytes(data)
    return manifest


def _codegen_text(gen: ca.CodeGenerator) -> tuple[str, str]:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        gen.generate(tmp + "/")
        return Path(tmp, "movosc_kernels.c").read_text(), Path(tmp, "movosc_kernels.h").read_text()


def main(argv: list[str] | None = None) -> int:
    import time

    argv = sys.argv[1:] if argv is None else argv
    outdir = Path(argv[0]) if argv else SYMBOLIC_DIR.parent / "generated"
    t0 = time.perf_counter()
    manifest = write(outdir)
    print(f"wrote {len(manifest['files'])} artifacts to {outdir} in {time.perf_counter() - t0:.1f} s "
          f"(sympy {manifest['sympy']}, casadi {manifest['casadi']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
