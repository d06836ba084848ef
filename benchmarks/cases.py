"""The benchmark cases: the paper's example and three larger ones built on the paper's beam.

All cases use the paper's time step (pi / (10 omega_b,5) = 4.2186e-4 s) so that every engine runs
the same number of steps whatever the number of modes (Newmark's average-acceleration scheme is
unconditionally stable; the cost of a step does not depend on dt). The larger cases are run over
shortened windows to keep `make bench` within minutes; each case says which.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

from movosc.runtime import Scenario
from movosc.runtime.paper import PAPER

DT = 4.218626e-4   # s, the paper's pi / (10 omega_b,5), rounded (printed 0.000422 s)


@dataclass(frozen=True)
class Case:
    name: str
    scenario: Scenario
    note: str
    ivp_t_end: float | None = None   # shorter window for solve_ivp (explicit DOP853 is slow when stiff)


def _scenario(modes: int, oscillators: list[dict], t_start: float, t_end: float, title: str) -> Scenario:
    data = copy.deepcopy(PAPER)
    data["title"] = title
    data["analysis"].update(modes=modes, t_start=t_start, t_end=t_end, dt=DT)
    data["oscillator"] = oscillators
    return Scenario.from_dict(data)


def _train(count: int, spacing: float, speed: float = 26.1, kinds: int = 2) -> list[dict]:
    """count oscillators at the given spacing, alternating the paper's two oscillators (kinds=2) or all the first."""
    base = PAPER["oscillator"]
    out = []
    for n in range(count):
        o = dict(base[n % kinds])
        o.update(entry_time=n * spacing / speed, speed=speed, acceleration=0.0)
        out.append(o)
    return out


def paper() -> Case:
    return Case("paper", Scenario.paper_example(), "Section 5 example as printed: 5 modes, 2 oscillators, -0.1..2 s")


def modes20_osc10() -> Case:
    s = _scenario(20, _train(10, 2.5), -0.05, 1.95, "20 modes x 10 oscillators")
    return Case("20x10", s, "10 alternating paper oscillators 2.5 m apart at 26.1 m/s (all 10 on the deck "
                            "at once), -0.05..1.95 s", ivp_t_end=0.25)


def modes100_osc5() -> Case:
    s = _scenario(100, _train(5, 5.0), -0.05, 1.0, "100 modes x 5 oscillators")
    return Case("100x5", s, "5 alternating paper oscillators 5 m apart at 26.1 m/s, window -0.05..1.0 s",
                ivp_t_end=0.0)


def stream() -> Case:
    s = _scenario(50, _train(200, 5.0, kinds=1), 10.0, 11.0, "stream of 200 oscillators, 50 modes")
    return Case("stream200", s, "200 equal oscillators (paper's first) 5 m apart at 26.1 m/s on 50 modes; "
                                "window 10..11 s of the 39 s passage (about 6 on the deck)", ivp_t_end=10.02)


def all_cases() -> list[Case]:
    return [paper(), modes20_osc10(), modes100_osc5(), stream()]
