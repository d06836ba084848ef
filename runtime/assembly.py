"""Compose the generated kernels into the normalised system of a scenario, for any n_b and n_v.

State ordering: the n_v oscillator coordinates first, then the n_b modal coordinates (Eqs. 23, 47).
Each oscillator contributes through its per-mode coupling kernel; its beam rows are the modal
projection of its interaction force (Eq. 5): X_bv = -P diag(f_X,v) and X_bb = -P f_X,b^T, with
P = [chi_b phi_k(z_i)] (n_b x n_v). The generated kernels carry every coefficient; this module only
places them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from .. import generated
from .model import Scenario

TAGS = {"absolute": "abs", "relative": "rel"}


def _outputs(fun: ca.Function, results) -> dict[str, ca.MX]:
    return {fun.name_out(i): results[i] for i in range(fun.n_out())}


@dataclass
class System:
    """The scenario's normalised matrices as CasADi functions of the oscillator kinematics.

    Inputs of every function: z, zd, zdd (n_v each, m, m/s, m/s^2), side (n_v: -1/0/+1, the
    one-sided limit at a support), and for `matrices` delta0, deltal (n_v, 1/m: the values of
    delta(z_i) and delta(z_i - l_b), zero to drop the impulses).
    """

    scenario: Scenario
    formulation: str

    def __post_init__(self):
        s = self.scenario
        self.n_b, self.n_v = s.n_modes, len(s.oscillators)
        self.n = self.n_b + self.n_v
        beam = s.beam
        self.beam_args = dict(l_b=beam.length, rhoA=beam.mass_per_length, g=s.analysis.gravity)
        modes = np.arange(1, self.n_b + 1, dtype=float)
        bm = generated.load("movosc_beam_mode").map(self.n_b)(
            j=modes, l_b=beam.length, rhoA=beam.mass_per_length, EJ=beam.bending_stiffness,
            zeta_b=beam.damping_ratio, g=s.analysis.gravity)
        self.modal = {k: np.asarray(val).ravel() for k, val in bm.items()}
        if not beam.self_weight:
            self.modal["p_static"] = np.zeros(self.n_b)

    @property
    def tag(self) -> str:
        return TAGS[self.formulation]

    def _params(self) -> dict[str, np.ndarray]:
        o = self.scenario.oscillators
        return {"m_v": np.array([x.mass for x in o]), "c_v": np.array([x.damping for x in o]),
                "k_v": np.array([x.stiffness for x in o])}

    @cached_property
    def oscillator(self) -> dict[str, np.ndarray]:
        """Constant oscillator-only coefficients (own diagonal, load, force), each of length n_v."""
        fun = generated.load(f"movosc_{self.tag}_oscillator").map(self.n_v)
        zeros = np.zeros(self.n_v)
        res = fun(z=zeros, zd=zeros, zdd=zeros, side=zeros, **self._params(), **self.beam_args)
        return {k: np.asarray(val).ravel() for k, val in res.items()}

    def _coupling(self, z, zd, zdd, side) -> dict[str, ca.MX]:
        """Per-mode coupling outputs as n_b x n_v matrices (symbolic in the kinematics)."""
        fun = generated.load(f"movosc_{self.tag}_coupling")
        nb, nv = self.n_b, self.n_v
        mapped = fun.map(nb * nv)
        rep = lambda x: ca.repmat(ca.reshape(x, 1, nv), nb, 1)  # noqa: E731  (n_b x n_v grid, column = oscillator)
        modes = np.repeat(np.arange(1, nb + 1, dtype=float)[:, None], nv, axis=1)
        par = {k: np.repeat(val[None, :], nb, axis=0) for k, val in self._params().items()}
        args = dict(k=modes, z=rep(z), zd=rep(zd), zdd=rep(zdd), side=rep(side), **par)
        flat = {k: ca.reshape(val, 1, nb * nv) if isinstance(val, (ca.MX, ca.SX)) else val.reshape(1, -1, order="F")
                for k, val in args.items()}
        res = mapped(**flat, **{k: np.full((1, nb * nv), val) for k, val in self.beam_args.items()})
        return {k: ca.reshape(val, nb, nv) for k, val in res.items()}

    def _symbols(self):
        nv = self.n_v
        return [ca.MX.sym(name, nv) for name in ("z", "zd", "zdd", "side")]

    def _assemble(self, cp: dict, d0, dl, regular: bool = True) -> tuple:
        """Dense normalised m, c, k, p from the coupling outputs (delta parts times d0, dl)."""
        nb, nv = self.n_b, self.n_v
        osc = self.oscillator
        P = cp["P"]

        def eff(name: str):
            base = cp[name] if regular else ca.MX.zeros(nb, nv)
            for tag, dvals in (("d0", d0), ("dl", dl)):
                if f"{name}_{tag}" in cp:
                    base = base + cp[f"{name}_{tag}"] @ ca.diag(dvals)
            return base

        mats = []
        for name in ("m", "c", "k"):
            vv = ca.diag(ca.DM(osc[f"{name}_vv"])) if regular else ca.MX.zeros(nv, nv)
            vb = eff(f"{name}_vb").T
            bv = -P @ ca.diag(ca.DM(osc[f"f{name}_v"])) if regular else ca.MX.zeros(nb, nv)
            bb = -P @ eff(f"f{name}_b").T
            if regular:
                own = {"m": np.ones(nb), "c": self.modal["xi"], "k": self.modal["omega2"]}[name]
                bb = bb + ca.diag(ca.DM(own))
            mats.append(ca.vertcat(ca.horzcat(vv, vb), ca.horzcat(bv, bb)))
        p = ca.vertcat(ca.DM(osc["p_v"]), ca.DM(self.modal["p_static"]) + P @ ca.DM(osc["f_0"]))
        return (*mats, p)

    @cached_property
    def matrices(self) -> ca.Function:
        """(z, zd, zdd, side, delta0, deltal) -> (m, c, k, p), normalised (Eqs. 23-24 or 47-48)."""
        z, zd, zdd, side = self._symbols()
        d0, dl = ca.MX.sym("delta0", self.n_v), ca.MX.sym("deltal", self.n_v)
        cp = self._coupling(z, zd, zdd, side)
        m, c, k, p = self._assemble(cp, d0, dl)
        return ca.Function(f"movosc_{self.tag}_system", [z, zd, zdd, side, d0, dl], [m, c, k, p],
                           ["z", "zd", "zdd", "side", "delta0", "deltal"], ["m", "c", "k", "p"]).expand()

    @cached_property
    def impulse_stiffness(self) -> ca.Function:
        """(z, zd, zdd, side, delta0, deltal) -> the delta parts of k alone (Eqs. 37c, 40c, 44c)."""
        z, zd, zdd, side = self._symbols()
        d0, dl = ca.MX.sym("delta0", self.n_v), ca.MX.sym("deltal", self.n_v)
        cp = self._coupling(z, zd, zdd, side)
        _, _, k, _ = self._assemble(cp, d0, dl, regular=False)
        return ca.Function(f"movosc_{self.tag}_impulse", [z, zd, zdd, side, d0, dl], [k],
                           ["z", "zd", "zdd", "side", "delta0", "deltal"], ["k_delta"]).expand()

    @cached_property
    def observation(self) -> ca.Function:
        """(z, zd, zdd, side) -> (F_q, F_qd, F_qdd, f_0, P): output force f = f_0 + F_q x + F_qd x' + F_qdd x''.

        The output force is Eq. (50) (absolute) or Eq. (29) (relative); P = [chi_b phi_k(z_i)] gives
        the wheel displacements u_w = P^T q_b.
        """
        z, zd, zdd, side = self._symbols()
        cp = self._coupling(z, zd, zdd, side)
        osc = self.oscillator
        rows = []
        for name in ("k", "c", "m"):
            own = ca.diag(ca.DM(osc[f"o_f{name}_v"]))
            beam = cp[f"o_f{name}_b"].T if f"o_f{name}_b" in cp else ca.MX.zeros(self.n_v, self.n_b)
            rows.append(ca.horzcat(own, beam))
        return ca.Function(f"movosc_{self.tag}_observation", [z, zd, zdd, side],
                           [*rows, ca.DM(osc["o_f_0"]), cp["P"]],
                           ["z", "zd", "zdd", "side"], ["F_q", "F_qd", "F_qdd", "f_0", "P"]).expand()

    def mode_values(self, z: np.ndarray) -> np.ndarray:
        """phi_j(z) for all modes at the points z (len(z) x n_b), kg^-1/2 (Eq. 4b)."""
        z = np.atleast_1d(np.asarray(z, dtype=float))
        fun = generated.load("movosc_mode_shape").map(self.n_b * z.size)
        jj = np.tile(np.arange(1, self.n_b + 1, dtype=float), z.size)
        zz = np.repeat(z, self.n_b)
        out = fun(j=jj, z=zz, l_b=self.beam_args["l_b"], rhoA=self.beam_args["rhoA"])
        return np.asarray(out["phi"]).reshape(z.size, self.n_b)

    def static_modal(self) -> np.ndarray:
        """q_b^(s) = Omega_b^-2 p_b^(s), the self-weight static state (Eq. 26)."""
        return self.modal["p_static"] / self.modal["omega2"]

    def initial_state(self) -> np.ndarray:
        """Eq. (26) (absolute) or Eq. (49) (relative): oscillators at rest, beam in its static state."""
        x = np.zeros(self.n)
        x[self.n_v:] = self.static_modal()
        if self.formulation == "relative":
            o = self.scenario.oscillators
            g = self.scenario.analysis.gravity
            x[: self.n_v] = [np.sqrt(x_.mass) * x_.mass * g / x_.stiffness for x_ in o]
        return x
