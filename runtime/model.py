"""The model a user holds: Beam, Oscillator, TimeLaw, Analysis, Scenario (SI units throughout).

Conventions: z from the left support, displacements positive downward, a positive speed travels
towards +z (entering at z = 0), a negative one towards -z (entering at z = l_b).
Constructing any of these validates it (see validation.py); the TOML reader builds them too.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import validation as v
from .validation import ScenarioError

FORMULATIONS = ("absolute", "relative")
IMPULSES = ("exact", "gauss", "none")


@dataclass(frozen=True)
class Beam:
    """Simply supported Euler-Bernoulli beam (Eq. 1) with one modal damping ratio for all modes."""

    length: float           # l_b [m]
    density: float          # rho_b [kg/m^3]
    youngs_modulus: float   # E_b [N/m^2]
    area: float             # A_b [m^2]
    inertia: float          # J_b [m^4]
    damping_ratio: float = 0.0  # zeta_b [-]
    self_weight: bool = True    # load the beam with rho_b A_b g (and start in that static state)
    where: str = field(default="beam", repr=False, compare=False)

    def __post_init__(self):
        w = self.where
        for name, unit in (("length", "m"), ("density", "kg/m^3"), ("youngs_modulus", "N/m^2"),
                           ("area", "m^2"), ("inertia", "m^4")):
            object.__setattr__(self, name, v.number(f"{w}.{name}", getattr(self, name), unit, positive=True))
        object.__setattr__(self, "damping_ratio",
                           v.number(f"{w}.damping_ratio", self.damping_ratio, "-", nonnegative=True))
        if self.damping_ratio >= 1:
            raise ScenarioError(f"{w}.damping_ratio", self.damping_ratio, "-", "must be < 1 (underdamped modes)")
        v.boolean(f"{w}.self_weight", self.self_weight)

    @property
    def mass_per_length(self) -> float:
        return self.density * self.area

    @property
    def bending_stiffness(self) -> float:
        return self.youngs_modulus * self.inertia

    @property
    def mass(self) -> float:
        """m_b = rho_b A_b l_b [kg]."""
        return self.mass_per_length * self.length

    def omega(self, j: int | np.ndarray) -> np.ndarray:
        """omega_b,j = (j pi / l_b)^2 sqrt(E_b J_b / (rho_b A_b)) [rad/s] (Eq. 6d)."""
        return (np.asarray(j) * math.pi / self.length) ** 2 * math.sqrt(self.bending_stiffness / self.mass_per_length)

    @property
    def fundamental_period(self) -> float:
        """T_b,1 = 2 pi / omega_b,1 [s]."""
        return float(2 * math.pi / self.omega(1))


@dataclass(frozen=True)
class TimeLaw:
    """z(t) = z_e + v (t - t_e) + a (t - t_e)^2 / 2 while the vehicle moves, at rest otherwise.

    entry_time t_e is the instant the oscillator reaches the deck (z_e = 0 when it travels towards
    +z, z_e = l_b towards -z); `position` overrides z_e, e.g. for an oscillator standing on the deck.
    The law holds before and after t_e, except that a vehicle never reverses: a braking one stops
    and stays where its speed reaches zero, and an accelerating one was at rest before its speed was
    zero (the instant is `rest_instant()`, made a grid node).
    """

    entry_time: float = 0.0     # t_e [s]
    speed: float = 0.0          # v at t_e [m/s]
    acceleration: float = 0.0   # a [m/s^2]
    position: float | None = None  # z(t_e) [m]; default 0 (towards +z) or l_b (towards -z)

    @property
    def direction(self) -> float:
        return float(np.sign(self.speed) if self.speed != 0 else np.sign(self.acceleration))

    def anchor(self, length: float) -> float:
        if self.position is not None:
            return self.position
        return 0.0 if self.direction >= 0 else length

    def rest_instant(self) -> float | None:
        """The instant the speed is zero (stop when braking, start when accelerating), if any."""
        if self.acceleration == 0.0:
            return None
        return self.entry_time - self.speed / self.acceleration

    def _clamped(self, t) -> np.ndarray:
        """Time clamped to the moving phase (the formula evaluated there gives the rest state)."""
        t = np.asarray(t, dtype=float)
        tr = self.rest_instant()
        if tr is None:
            return t
        braking = self.speed * self.acceleration < 0
        return np.minimum(t, tr) if braking else np.maximum(t, tr)

    def moving(self, t, side: float = 1.0) -> np.ndarray:
        """1 while moving, 0 at rest; at the rest instant itself the one-sided value (side = -1/+1)."""
        t = np.asarray(t, dtype=float)
        tr = self.rest_instant()
        if tr is None:
            return np.ones_like(t) if self.direction != 0 else np.zeros_like(t)
        braking = self.speed * self.acceleration < 0
        before = (t < tr) | ((t == tr) & (side < 0))
        return (before if braking else ~before).astype(float)

    def z(self, t, length: float) -> np.ndarray:
        s = self._clamped(t) - self.entry_time
        return self.anchor(length) + self.speed * s + 0.5 * self.acceleration * s * s

    def zd(self, t) -> np.ndarray:
        return self.speed + self.acceleration * (self._clamped(t) - self.entry_time)

    def zdd(self, t, side: float = 1.0) -> np.ndarray:
        return self.acceleration * self.moving(t, side)

    def crossings(self, length: float, t0: float, t1: float) -> list[tuple[float, float, int]]:
        """Instants in [t0, t1] where the path crosses a support: (t, z*, window jump +1 entry / -1 exit)."""
        out = []
        za, vel, acc = self.anchor(length), self.speed, self.acceleration
        for zs in (0.0, length):
            c = za - zs
            if acc == 0.0:
                roots = [] if vel == 0.0 else [-c / vel]
            else:
                disc = vel * vel - 2.0 * acc * c
                if disc < 0:
                    continue
                r = math.sqrt(disc)
                roots = sorted({(-vel - r) / acc, (-vel + r) / acc}) if c != 0.0 else sorted({0.0, -2.0 * vel / acc})
            for s in roots:
                t = self.entry_time + s
                speed = vel + acc * s
                if not (t0 <= t <= t1) or speed == 0.0 or np.sign(speed) != self.direction:
                    continue  # outside the interval, or on the reversed branch the vehicle never takes
                entering = (speed > 0) == (zs == 0.0)
                out.append((t, zs, 1 if entering else -1))
        return sorted(out)


@dataclass(frozen=True)
class Oscillator:
    """A mass on a spring-dashpot riding on the deck (one wheel, permanent contact)."""

    mass: float        # m_v [kg]
    stiffness: float   # k_v [N/m]
    damping: float     # c_v [N s/m]
    law: TimeLaw = TimeLaw()
    where: str = field(default="oscillator[1]", repr=False, compare=False)

    def __post_init__(self):
        w = self.where
        object.__setattr__(self, "mass", v.number(f"{w}.mass", self.mass, "kg", positive=True))
        object.__setattr__(self, "stiffness", v.number(f"{w}.stiffness", self.stiffness, "N/m", positive=True))
        object.__setattr__(self, "damping", v.number(f"{w}.damping", self.damping, "N s/m", nonnegative=True))
        law = self.law
        fields = {"entry_time": v.number(f"{w}.entry_time", law.entry_time, "s"),
                  "speed": v.number(f"{w}.speed", law.speed, "m/s"),
                  "acceleration": v.number(f"{w}.acceleration", law.acceleration, "m/s^2")}
        if law.position is not None:
            fields["position"] = v.number(f"{w}.position", law.position, "m")
        object.__setattr__(self, "law", dataclasses.replace(law, **fields))

    @property
    def frequency(self) -> float:
        """omega_v = sqrt(k_v / m_v) [rad/s]."""
        return math.sqrt(self.stiffness / self.mass)

    @property
    def damping_ratio(self) -> float:
        return self.damping / (2 * math.sqrt(self.mass * self.stiffness))


@dataclass(frozen=True)
class Analysis:
    """Modal truncation, time span, step and Newmark parameters."""

    modes: int = 5                 # n_b
    t_start: float = 0.0           # t_0 [s]
    t_end: float = 1.0             # [s]
    dt: float | str = "auto"       # [s] or "auto" = pi / (10 omega_b,nb)
    gravity: float = 9.81          # g [m/s^2]
    newmark_beta: float = 0.25
    newmark_gamma: float = 0.5

    def __post_init__(self):
        w = "analysis"
        object.__setattr__(self, "modes", v.number(f"{w}.modes", self.modes, "-", integer=True, minimum=1))
        t0 = v.number(f"{w}.t_start", self.t_start, "s")
        t1 = v.number(f"{w}.t_end", self.t_end, "s")
        if not t1 > t0:
            raise ScenarioError(f"{w}.t_end", t1, "s", f"must be > analysis.t_start = {t0:g} s")
        object.__setattr__(self, "t_start", t0)
        object.__setattr__(self, "t_end", t1)
        if isinstance(self.dt, str):
            v.choice(f"{w}.dt", self.dt, ("auto",))
        else:
            object.__setattr__(self, "dt", v.number(f"{w}.dt", self.dt, "s", positive=True))
        object.__setattr__(self, "gravity", v.number(f"{w}.gravity", self.gravity, "m/s^2", nonnegative=True))
        beta = v.number(f"{w}.newmark_beta", self.newmark_beta, "-", positive=True)
        gamma = v.number(f"{w}.newmark_gamma", self.newmark_gamma, "-", positive=True)
        if gamma < 0.5 or beta < 0.25 * (gamma + 0.5) ** 2 - 1e-15:
            raise ScenarioError(f"{w}.newmark_beta", beta, "-",
                                f"with newmark_gamma = {gamma:g} the scheme must be unconditionally stable: "
                                "gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4 (default 1/4, 1/2)")
        object.__setattr__(self, "newmark_beta", beta)
        object.__setattr__(self, "newmark_gamma", gamma)


BEAM_KEYS = ("length", "density", "youngs_modulus", "area", "inertia", "damping_ratio", "self_weight")
ANALYSIS_KEYS = ("modes", "t_start", "t_end", "dt", "gravity", "newmark_beta", "newmark_gamma")
OSCILLATOR_KEYS = ("mass", "stiffness", "damping", "entry_time", "speed", "acceleration", "position")
STREAM_KEYS = ("count", "spacing") + OSCILLATOR_KEYS
TOP_KEYS = ("title", "beam", "analysis", "oscillator", "stream")


@dataclass(frozen=True)
class Scenario:
    """Everything that defines one simulation: beam, oscillators, analysis settings."""

    beam: Beam
    oscillators: tuple[Oscillator, ...]
    analysis: Analysis = Analysis()
    title: str = ""

    def __post_init__(self):
        object.__setattr__(self, "oscillators", tuple(self.oscillators))
        if not self.oscillators:
            raise ScenarioError("oscillator", [], "-", "at least one [[oscillator]] or [[stream]] is needed")
        t0, t1 = self.analysis.t_start, self.analysis.t_end
        for i, osc in enumerate(self.oscillators, 1):
            zs = osc.law.z(np.array([t0, t1]), self.beam.length)
            on_deck = any(0 < z < self.beam.length for z in zs)
            if not on_deck and not osc.law.crossings(self.beam.length, t0, t1):
                v.warn(f"{osc.where} never reaches the deck between t_start = {t0:g} s and t_end = {t1:g} s "
                       f"(z goes from {zs[0]:.4g} m to {zs[1]:.4g} m); check its entry_time and speed")

    # --- derived quantities ------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return self.analysis.modes

    @property
    def dt(self) -> float:
        """The time step [s]: analysis.dt, or pi / (10 omega_b,nb) for "auto" (Section 5)."""
        if self.analysis.dt == "auto":
            return float(math.pi / (10 * self.beam.omega(self.n_modes)))
        return float(self.analysis.dt)

    def static_sag(self, i: int) -> float:
        """m_v,i g / k_v,i [m] (0-based i)."""
        o = self.oscillators[i]
        return o.mass * self.analysis.gravity / o.stiffness

    def crossings(self) -> list[tuple[float, int, float, int]]:
        """All support crossings in the analysed interval: (t, oscillator index, z*, window jump)."""
        out = []
        for i, osc in enumerate(self.oscillators):
            out += [(t, i, zs, d) for t, zs, d in osc.law.crossings(self.beam.length, self.analysis.t_start,
                                                                      self.analysis.t_end)]
        return sorted(out)

    def rest_instants(self) -> list[float]:
        """Instants in the interval where an oscillator stops or starts (z'' jumps): grid nodes too."""
        t0, t1 = self.analysis.t_start, self.analysis.t_end
        out = {o.law.rest_instant() for o in self.oscillators}
        return sorted(t for t in out if t is not None and t0 < t < t1)

    def replace(self, **analysis_changes) -> "Scenario":
        """A copy with some analysis settings changed (e.g. modes=10, dt=1e-4)."""
        return dataclasses.replace(self, analysis=dataclasses.replace(self.analysis, **analysis_changes))

    # --- serialisation -----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The fully resolved scenario (every default filled in), in TOML key names."""
        beam = {k: getattr(self.beam, k) for k in BEAM_KEYS}
        analysis = {k: getattr(self.analysis, k) for k in ANALYSIS_KEYS}
        analysis["dt_resolved"] = self.dt
        oscs = []
        for o in self.oscillators:
            d = {"mass": o.mass, "stiffness": o.stiffness, "damping": o.damping, "entry_time": o.law.entry_time,
                 "speed": o.law.speed, "acceleration": o.law.acceleration, "position": o.law.anchor(self.beam.length)}
            oscs.append(d)
        return {"title": self.title, "beam": beam, "analysis": analysis, "oscillator": oscs}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Scenario":
        """Build from TOML-shaped data ([beam], [analysis], [[oscillator]], [[stream]])."""
        v.known_keys("scenario", data, TOP_KEYS)
        if "beam" not in data:
            raise ScenarioError("beam", None, "-", "a [beam] table is required")
        beam_data = data["beam"]
        v.known_keys("beam", beam_data, BEAM_KEYS)
        missing = [k for k in BEAM_KEYS[:5] if k not in beam_data]
        if missing:
            raise ScenarioError(f"beam.{missing[0]}", None, "-", f"is required (missing: {', '.join(missing)})")
        beam = Beam(**beam_data)
        an = data.get("analysis", {})
        v.known_keys("analysis", an, ANALYSIS_KEYS)
        analysis = Analysis(**an)
        oscs: list[Oscillator] = []
        for n, od in enumerate(_table_list(data, "oscillator"), 1):
            oscs.append(_oscillator(od, f"oscillator[{n}]"))
        for n, sd in enumerate(_table_list(data, "stream"), 1):
            oscs += _stream(sd, f"stream[{n}]", beam.length)
        title = data.get("title", "")
        if not isinstance(title, str):
            raise ScenarioError("title", title, "-", "must be a string")
        return cls(beam, tuple(oscs), analysis, title)

    @classmethod
    def from_toml(cls, path: str | Path) -> "Scenario":
        p = Path(path)
        try:
            text = p.read_text()
        except OSError as exc:
            raise ScenarioError("scenario file", str(p), "-", f"cannot be read ({exc.strerror})") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ScenarioError("scenario file", str(p), "-", f"is not valid TOML: {exc}") from None
        return cls.from_dict(data)

    @classmethod
    def paper_example(cls) -> "Scenario":
        """Section 5 of Muscolino, Palmeri & Sofi (2009): 27.5 m beam, two oscillators, 5 modes."""
        from .paper import PAPER

        return cls.from_dict(PAPER)


def _table_list(data: dict, key: str) -> list[dict]:
    items = data.get(key, [])
    if isinstance(items, dict):
        items = [items]
    if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
        raise ScenarioError(key, items, "-", f"must be an array of tables ([[{key}]])")
    return items


def _oscillator(d: dict, where: str) -> Oscillator:
    v.known_keys(where, d, OSCILLATOR_KEYS)
    for key in ("mass", "stiffness"):
        if key not in d:
            raise ScenarioError(f"{where}.{key}", None, "-", "is required")
    law = TimeLaw(d.get("entry_time", 0.0), d.get("speed", 0.0), d.get("acceleration", 0.0), d.get("position"))
    return Oscillator(d["mass"], d["stiffness"], d.get("damping", 0.0), law, where=where)


def _stream(d: dict, where: str, length: float) -> list[Oscillator]:
    """A train of identical oscillators at a fixed spacing, sharing one rigid time law."""
    v.known_keys(where, d, STREAM_KEYS)
    for key, unit in (("count", "-"), ("spacing", "m")):
        if key not in d:
            raise ScenarioError(f"{where}.{key}", None, unit, "is required (a stream needs count and spacing)")
    count = v.number(f"{where}.count", d["count"], "-", integer=True, minimum=1)
    spacing = v.number(f"{where}.spacing", d["spacing"], "m", positive=True)
    lead = _oscillator({k: d[k] for k in OSCILLATOR_KEYS if k in d}, where)
    law = lead.law
    if law.speed == 0.0:
        raise ScenarioError(f"{where}.speed", law.speed, "m/s", "a stream must move (speed != 0)")
    out = []
    direction = 1.0 if law.speed > 0 else -1.0
    for n in range(count):
        # oscillator n trails the lead by n * spacing: it is at the anchor when the lead is n*spacing further
        back = n * spacing
        if law.acceleration == 0.0:
            s = back / abs(law.speed)
        else:
            disc = law.speed ** 2 + 2 * law.acceleration * direction * back
            if disc < 0:
                raise ScenarioError(f"{where}.count", count, "-",
                                    f"oscillator {n + 1} of the stream stops before reaching the deck")
            s = (-law.speed + direction * math.sqrt(disc)) / law.acceleration
        te = law.entry_time + s
        law_n = TimeLaw(te, law.speed + law.acceleration * s, law.acceleration, law.position)
        out.append(Oscillator(lead.mass, lead.stiffness, lead.damping, law_n, where=f"{where}#{n + 1}"))
    return out
