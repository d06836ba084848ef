"""Parameter studies: many runs of one scenario, one row of design figures per case.

    >>> from movosc.runtime import sweep
    >>> res = sweep(vary={"speed": "20:40:10"}, out="out/sweep")        # the paper's example
    >>> res.column("daf")

The study works on the TOML-shaped scenario data (see spec.py for the addresses and specs):
each --vary gives a parameter and its values, several of them make a grid (itertools.product, the
first --vary outermost), and case i is the i-th point of that grid. For each case the data is
copied, the values are written in, the Scenario is built and validated, and simulate() runs it.

Output folder (all written by this module):
    study.json          the base scenario data, the varied parameters and values, the options, the columns
    cases.csv           one row per case: case, the varied values, the figures, warnings, status, error
    envelopes.jsonl     one line per successful case: its envelopes along the span (for resume)
    envelope.csv        the envelope over all cases: z, extremes with their time and case
    *.png               DAF, peak forces and deck acceleration against the varied parameter; envelopes

cases.csv is appended and flushed as each case completes (in completion order), so an interrupted
sweep keeps what it finished. At the end the file is rewritten sorted by case, so a sweep that was
interrupted and resumed leaves exactly the file an uninterrupted one does (the figures are
deterministic, floats are written with repr and read back exactly). --resume keeps every complete
row whose varied values match the study and runs the rest; a truncated last line is dropped.
A case that raises (an invalid value, a failed integration) is recorded with status "failed" and
its error message; the others go on. Failed cases are kept on --resume unless retry_failed is set.
"""

from __future__ import annotations

import copy
import csv
import io
import itertools
import json
import math
import os
import sys
import warnings
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ...model import FORMULATIONS, IMPULSES, Scenario
from ...model.files import table_list
from ...model.validation import ScenarioError, ScenarioWarning, choice, number
from ...model.vehicles import Oscillator
from ...outputs import envelopes as env_mod
from ...outputs.design_checks import (
    DeckLimit,
    QuasiStatic,
    daf,
    midspan_acceleration,
    modes_for_deck_acceleration,
)
from .spec import (
    Parameter,
    format_value,
    parse_parameter,
    parse_spec,
    parse_value,
    parse_vary,
)

STATUS_OK, STATUS_FAILED = "ok", "failed"
RUN_OPTIONS = ("formulation", "impulses", "sigma", "engine")   # passed to simulate(), the same for every case
OUTPUT_FILES = ("cases.csv", "envelopes.jsonl", "envelope.csv", "daf.png", "forces.png", "deck_acceleration.png",
                "envelope.png")

# figure columns of every case: (name, unit, meaning)
CASE_COLUMNS = [
    ("t_end", "s", "end of the analysed interval (after --after-exit)"),
    ("u_mid_max", "m", "max midspan deflection (self weight included, positive downward)"),
    ("t_u_mid_max", "s", "its time"),
    ("u_static_mid", "m", "midspan deflection of the self-weight static state"),
    ("u_qs_max", "m", "quasi-static peak: max midspan deflection under the weights m_i g moved statically"),
    ("t_u_qs_max", "s", "its time"),
    ("daf", "-", "(u_mid_max - u_static_mid) / u_qs_max"),
    ("a_mid_max_abs", "m/s^2", "max |midspan deck acceleration|"),
    ("t_a_mid_max_abs", "s", "its time"),
    ("deck_acc_limit", "m/s^2", "the EN 1990 A2 limit applied (--track / --deck-limit)"),
    ("deck_acc_exceeded", "-", "a_mid_max_abs > deck_acc_limit"),
    ("f_max", "N", "max interaction force over all contacts (positive pressing on the deck)"),
    ("f_min", "N", "min interaction force over all contacts"),
    ("contact_loss", "-", "some interaction force < 0 (the wheel would lift off; permanent contact is assumed)"),
    ("osc_acc_max_abs", "m/s^2", "max |absolute vertical acceleration| over all vehicle masses (oscillators, bodies)"),
]
# per contact ({c}: the contact's name without "f_", e.g. 1 or 2.1) and per vehicle with a mass ({i}: 1-based)
CONTACT_COLUMNS = [
    ("f_{c}_max", "N", "max interaction force of contact f_{c}"), ("t_f_{c}_max", "s", "its time"),
    ("f_{c}_min", "N", "min interaction force of contact f_{c}"), ("t_f_{c}_min", "s", "its time"),
    ("contact_loss_{c}", "-", "f_{c}_min < 0"),
]
ACC_COLUMNS = [
    ("osc_acc_{i}_max_abs", "m/s^2", "max |absolute vertical acceleration| of vehicle {i}'s mass (its first body "
                                     "for a multibody vehicle; ride comfort)"),
    ("t_osc_acc_{i}_max_abs", "s", "its time"),
]
OSC_COLUMNS = CONTACT_COLUMNS + ACC_COLUMNS      # an oscillator: one contact, one mass
TAIL_COLUMNS = [("warnings", "-", "scenario warnings of the case, ' | '-separated"),
                ("status", "-", "ok or failed"), ("error", "-", "the error of a failed case")]
BOOL_COLUMNS = {"deck_acc_exceeded", "contact_loss"}
TEXT_COLUMNS = {"warnings", "status", "error"}


@dataclass(frozen=True)
class CaseOptions:
    """How every case is run and judged (the same for all cases of a study)."""

    formulation: str = "absolute"
    impulses: str = "exact"
    sigma: float | None = None
    engine: str = "auto"               # simulate()'s default: the compiled engine
    after_exit: float | None = None    # [s] end each case this long after the last oscillator leaves the span
    track: str = "ballasted"           # EN 1990 A2 deck-acceleration limit: ballasted 3.5, direct 5 m/s^2
    deck_limit: float | None = None    # [m/s^2] overrides the track's limit
    envelope_points: int = 51          # points along the span for the envelopes (0: none)
    envelope_self_weight: bool = False # envelopes of the total response instead of the traffic-induced part

    def __post_init__(self):
        choice("formulation", self.formulation, FORMULATIONS)
        choice("impulses", self.impulses, IMPULSES)
        if self.sigma is not None:
            number("sigma", self.sigma, "-", positive=True)
        if self.after_exit is not None:
            object.__setattr__(self, "after_exit", number("--after-exit", self.after_exit, "s", nonnegative=True))
        number("--envelope-points", self.envelope_points, "-", integer=True, minimum=0)
        if self.envelope_points == 1:
            raise ScenarioError("--envelope-points", 1, "-", "must be 0 (no envelopes) or >= 2")
        DeckLimit(self.track, self.deck_limit)

    @property
    def limit(self) -> DeckLimit:
        return DeckLimit(self.track, self.deck_limit)


# --- the scenario data ---------------------------------------------------------------------------
def scenario_data(scenario: Scenario | Mapping | str | Path | None) -> dict:
    """TOML-shaped data of the base scenario: a file's tables as written (streams stay streams),
    a dict as given, the paper's example for None; a Scenario object gives its resolved to_dict()
    (its streams are then already expanded into oscillators)."""
    if scenario is None:
        from ...model.paper import PAPER

        data = copy.deepcopy(PAPER)
    elif isinstance(scenario, (str, Path)):
        from ...model.files import load_toml

        Scenario.from_toml(scenario)          # the same errors as `movosc run`
        data = load_toml(scenario)            # with the file's directory, for a relative [profile] file
    elif isinstance(scenario, Scenario):
        data = scenario.to_dict()
        data["analysis"].pop("dt_resolved", None)
        for od, o in zip(data["oscillator"], scenario.oscillators):
            if o.law.position is None:
                del od["position"]   # the default anchor: keeps following the direction of a varied speed
    elif isinstance(scenario, Mapping):
        data = copy.deepcopy(dict(scenario))
    else:
        raise ScenarioError("scenario", type(scenario).__name__, "-",
                            "must be a Scenario, TOML-shaped data (dict), a TOML file path, or None")
    for key in ("oscillator", "stream"):
        if isinstance(data.get(key), dict):
            data[key] = [data[key]]
    return data


def n_oscillators(data: dict) -> int:
    """How many oscillators the data defines (streams counted by their count), without building it."""
    n = len(data.get("oscillator", []))
    for sd in data.get("stream", []):
        c = sd.get("count")
        n += c if isinstance(c, int) and not isinstance(c, bool) and c > 0 else 0
    return n


def _vehicle_columns(data: dict, n_oscillators_: int) -> list[tuple[int, list[str], bool]]:
    """Per vehicle (1-based index, its contacts' labels, whether it has a mass): from the base scenario,
    or, when only oscillators and streams are given (their count may vary), one contact each."""
    if not (table_list(data, "vehicle") or table_list(data, "train")):
        return [(i, [str(i)], True) for i in range(1, n_oscillators_ + 1)]
    try:
        sc = _quiet_scenario(data)
    except ScenarioError:          # the base data is not a scenario on its own: the cases will say why
        return []
    out = []
    for i, veh in enumerate(sc.vehicles, 1):
        labels = [ref.name[2:] for ref in sc.contacts if ref.vehicle == i - 1]
        out.append((i, labels, veh.n_dof > 0))
    return out


def _quiet_scenario(data: dict) -> Scenario:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        return Scenario.from_dict(data)


def resolve_span(data: dict, after_exit: float | None) -> dict:
    """With after_exit, set analysis.t_end to the last exit from the span plus after_exit seconds."""
    if after_exit is None:
        return data
    sc = _quiet_scenario(data)
    L, t0 = sc.beam.length, sc.analysis.t_start
    exits = []
    for o in sc.oscillators:
        out = [t for t, zs, jump in o.law.crossings(L, t0, t0 + 1e7) if jump < 0]
        if not out:
            raise ScenarioError(f"{o.where}", None, "-", "never leaves the span after analysis.t_start, so "
                                                         "--after-exit cannot place analysis.t_end")
        exits.append(out[-1])
    data = copy.deepcopy(data)
    data.setdefault("analysis", {})["t_end"] = max(exits) + after_exit
    return data


def build_case(data: dict, options: CaseOptions) -> Scenario:
    """The Scenario a case runs: its data with the span resolved, built and validated."""
    return Scenario.from_dict(resolve_span(data, options.after_exit))


# --- one case ------------------------------------------------------------------------------------
def case_figures(result, options: CaseOptions) -> dict[str, Any]:
    """The row figures of one run (see CASE_COLUMNS / OSC_COLUMNS)."""
    sc = result.scenario
    pk = result.peaks()
    out: dict[str, Any] = {"t_end": sc.analysis.t_end,
                           "u_mid_max": pk["u_mid_max"]["value"], "t_u_mid_max": pk["u_mid_max"]["t"],
                           "u_static_mid": result.u_static_mid}
    u_qs, t_qs = QuasiStatic(sc).peak(result.t)
    out.update(u_qs_max=u_qs, t_u_qs_max=t_qs, daf=daf(out["u_mid_max"], out["u_static_mid"], u_qs))
    ta, acc, _ = midspan_acceleration(result)
    k = int(np.argmax(np.abs(acc)))
    limit = options.limit.limit
    out.update(a_mid_max_abs=float(abs(acc[k])), t_a_mid_max_abs=float(ta[k]), deck_acc_limit=limit,
               deck_acc_exceeded=bool(abs(acc[k]) > limit))
    idx, f_left = result.forces_left
    per = {}
    times = np.concatenate([result.t, result.t[idx]])
    for c, ref in enumerate(sc.contacts):
        f = pk[ref.name]
        n = ref.name[2:]
        per.update({f"f_{n}_max": f["max"]["value"], f"t_f_{n}_max": f["max"]["t"],
                    f"f_{n}_min": f["min"]["value"], f"t_f_{n}_min": f["min"]["t"],
                    f"contact_loss_{n}": bool(f["min"]["value"] < 0)})
    acc = _vehicle_accelerations(result, idx, f_left)
    for i, veh in enumerate(sc.vehicles):
        if veh.n_dof == 0:
            continue
        a_i = np.abs(acc[:, i])
        j = int(np.argmax(a_i))
        per.update({f"osc_acc_{i + 1}_max_abs": float(a_i[j]), f"t_osc_acc_{i + 1}_max_abs": float(times[j])})
    names = [ref.name[2:] for ref in sc.contacts]
    out.update(f_max=max(per[f"f_{n}_max"] for n in names), f_min=min(per[f"f_{n}_min"] for n in names))
    accs = [per[f"osc_acc_{i + 1}_max_abs"] for i, veh in enumerate(sc.vehicles) if veh.n_dof > 0]
    out["osc_acc_max_abs"] = max(accs) if accs else float("nan")
    out["contact_loss"] = bool(out["f_min"] < 0)
    out.update(per)
    return out


def _vehicle_accelerations(result, idx: np.ndarray, f_left: np.ndarray) -> np.ndarray:
    """Each vehicle's absolute vertical acceleration at the nodes, then again with left limits at the
    event nodes (N + len(idx), n_vehicles): g - f/m for an oscillator (Eqs. 8, 29), the first body's
    bounce for a multibody vehicle (Result.oscillator_acceleration), NaN for a moving force."""
    sc = result.scenario
    acc = result.oscillator_acceleration
    left = acc[idx].copy()
    c = 0
    for i, veh in enumerate(sc.vehicles):
        if isinstance(veh, Oscillator):
            left[:, i] = sc.analysis.gravity - f_left[:, c] / veh.mass
        elif veh.n_dof and idx.size:
            left[:, i] = np.array([result.trajectory.left[k][1][sc.dof_offsets[i]] for k in idx])
        c += len(veh.contacts)
    return np.vstack([acc, left])


def run_case(index: int, data: dict, options: CaseOptions) -> dict:
    """Build, simulate and evaluate one case; never raises for a bad case (status "failed" instead).

    The outcome also carries the case's CPU time (cpu_s, for on_case callbacks and benchmarks; it is
    not written to cases.csv, which stays deterministic)."""
    import time

    from ...simulate import simulate

    cpu0 = time.process_time()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ScenarioWarning)
            scenario = build_case(data, options)
            result = simulate(scenario, options.formulation, options.impulses, options.sigma,
                              engine=options.engine, progress=False)
        msgs = list(dict.fromkeys(str(w.message) for w in caught if issubclass(w.category, ScenarioWarning)))
        need = modes_for_deck_acceleration(scenario)
        if scenario.n_modes < need:
            msgs.append(f"EN 1990 A2 (A2.4.4.2.1) asks deck accelerations to include frequencies up to "
                        f"max(30 Hz, 1.5 f_1, f_3): {need} modes here, analysis.modes = {scenario.n_modes}")
        figures = case_figures(result, options)
        envelope = line = None
        if options.envelope_points:
            envelope = env_mod.of_run(result, options.envelope_points, options.envelope_self_weight).to_record()
            line = _envelope_line(index, envelope)     # encoded here, in parallel, not in the sweep's process
        return {"case": index, "status": STATUS_OK, "figures": figures, "warnings": msgs, "envelope": envelope,
                "envelope_line": line, "cpu_s": time.process_time() - cpu0}
    except Exception as exc:  # a bad case is recorded, the study goes on
        return {"case": index, "status": STATUS_FAILED, "error": f"{type(exc).__name__}: {exc}",
                "parameter": getattr(exc, "parameter", None), "cpu_s": time.process_time() - cpu0}


# --- the study -----------------------------------------------------------------------------------
class Study:
    """A base scenario, the varied parameters and their values, and the case options."""

    def __init__(self, scenario=None, vary=(), options: CaseOptions | None = None, base: Path | None = None):
        self.data = scenario_data(scenario)
        self.options = options or CaseOptions()
        pairs = _vary_pairs(vary, base)
        if not pairs:
            raise ScenarioError("--vary", None, "-", "a sweep needs at least one --vary PARAM=SPEC")
        addresses = [a for a, _ in pairs]
        dup = {a for a in addresses if addresses.count(a) > 1}
        if dup:
            raise ScenarioError("--vary", sorted(dup)[0], "-", "is given twice; give each parameter once")
        self.parameters: list[Parameter] = [parse_parameter(a, self.data) for a, _ in pairs]
        self.values: list[list[Any]] = [list(v) for _, v in pairs]
        self.grid: list[tuple] = list(itertools.product(*self.values))
        if any(p.key == "count" for p in self.parameters):   # the number of oscillators varies
            self.n_v = max((n_oscillators(self.case_data(i)) for i in range(len(self.grid))), default=0)
        else:
            self.n_v = n_oscillators(self.data)
        self.vehicle_columns = _vehicle_columns(self.data, self.n_v)

    def __len__(self) -> int:
        return len(self.grid)

    @property
    def addresses(self) -> list[str]:
        return [p.address for p in self.parameters]

    def case_values(self, i: int) -> dict[str, Any]:
        return dict(zip(self.addresses, self.grid[i]))

    def case_data(self, i: int) -> dict:
        """The TOML-shaped data of case i (a fresh copy)."""
        data = copy.deepcopy(self.data)
        for p, value in zip(self.parameters, self.grid[i]):
            p.apply(data, value)
        return data

    def case_scenario(self, i: int) -> Scenario:
        """The Scenario case i runs (simulate() of it reproduces the case's row exactly)."""
        return build_case(self.case_data(i), self.options)

    @cached_property
    def columns(self) -> list[tuple[str, str, str]]:
        cols = [("case", "-", "case index (0-based, grid order: the first --vary varies slowest)")]
        cols += [(p.address, p.unit, "varied parameter") for p in self.parameters]
        cols += CASE_COLUMNS
        for i, contacts, has_mass in self.vehicle_columns:
            for c in contacts:
                cols += [(n.format(c=c), u, m.format(c=c)) for n, u, m in CONTACT_COLUMNS]
            if has_mass:
                cols += [(n.format(i=i), u, m.format(i=i)) for n, u, m in ACC_COLUMNS]
        return cols + TAIL_COLUMNS

    @property
    def contact_labels(self) -> list[str]:
        """The contacts' names without "f_" (1, 2, ... or 1.1, 1.2, ...), in column order."""
        return [c for _, contacts, _ in self.vehicle_columns for c in contacts]

    @cached_property
    def header(self) -> list[str]:
        return [c[0] for c in self.columns]

    def describe(self) -> dict:
        """study.json: what defines the study (compared on resume)."""
        return _jsonable({"scenario": self.data,
                          "vary": [{"parameter": p.address, "unit": p.unit, "values": v}
                                   for p, v in zip(self.parameters, self.values)],
                          "options": asdict(self.options), "cases": len(self),
                          "columns": [{"name": n, "unit": u, "meaning": m} for n, u, m in self.columns]})

    def row(self, outcome: dict) -> list[str]:
        """The cases.csv row (strings) of one outcome."""
        i = outcome["case"]
        cells = {"case": str(i)}
        cells.update({a: format_value(v) for a, v in self.case_values(i).items()})
        if outcome["status"] == STATUS_OK:
            cells.update({k: format_value(v) for k, v in outcome["figures"].items()})
            cells["warnings"] = " | ".join(" ".join(w.split()) for w in outcome.get("warnings", []))
        cells["status"] = outcome["status"]
        cells["error"] = " ".join(str(outcome.get("error", "")).split())
        return [cells.get(h, "") for h in self.header]

    def typed(self, row: list[str]) -> dict[str, Any]:
        """A cases.csv row as Python values (floats, ints, bools, None for empty)."""
        out: dict[str, Any] = {}
        varied = set(self.addresses)
        for h, cell in zip(self.header, row):
            if h in TEXT_COLUMNS:
                out[h] = cell
            elif cell == "":
                out[h] = None
            elif h == "case":
                out[h] = int(cell)
            elif h in varied:
                out[h] = parse_value(cell)
            elif h in BOOL_COLUMNS or h.startswith("contact_loss_"):
                out[h] = cell == "true"
            else:
                out[h] = float(cell)
        return out


def _vary_pairs(vary, base: Path | None) -> list[tuple[str, list]]:
    if isinstance(vary, Mapping):
        items = list(vary.items())
    elif isinstance(vary, str):
        items = [parse_vary(vary, base)]
    else:
        items = [parse_vary(v, base) if isinstance(v, str) else tuple(v) for v in vary]
    pairs = []
    for address, values in items:
        if isinstance(values, str):
            values = parse_spec(values, base)
        elif isinstance(values, (int, float, bool)):
            values = [values]
        values = [v.item() if isinstance(v, np.generic) else v for v in values]
        if not values:
            raise ScenarioError("--vary", address, "-", "has no values")
        pairs.append((str(address), values))
    return pairs


def _jsonable(obj):
    return json.loads(json.dumps(obj, default=lambda o: o.item() if isinstance(o, np.generic) else str(o)))


# --- results -------------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """Every case's row, the envelope over the sweep, and the files written."""

    study: Study
    table: list[list[str]]                       # cases.csv rows (strings), sorted by case
    envelope: env_mod.Envelope | None = None
    paths: dict[str, Path] = field(default_factory=dict)
    ran: int = 0                                 # cases run by this call
    skipped: int = 0                             # cases taken from an earlier (resumed) run
    notes: list[str] = field(default_factory=list)

    @cached_property
    def rows(self) -> list[dict[str, Any]]:
        """The rows as Python values (typed once: the figures read them several times)."""
        return [self.study.typed(r) for r in self.table]

    def column(self, name: str) -> np.ndarray:
        """One column over all cases as a float array (NaN where empty, e.g. failed cases)."""
        if name not in self.study.header:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.study.header)}")
        vals = [r[name] for r in self.rows]
        if name in TEXT_COLUMNS:
            return np.array(vals, dtype=object)
        return np.array([np.nan if v is None or isinstance(v, str) else float(v) for v in vals])

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] != STATUS_OK]

    def worst(self, name: str, kind: str = "max") -> dict[str, Any] | None:
        """The row with the largest (or smallest) value of a column among the successful cases."""
        ok = [r for r in self.rows if r["status"] == STATUS_OK and isinstance(r.get(name), float)
              and math.isfinite(r[name])]
        if not ok:
            return None
        return (max if kind == "max" else min)(ok, key=lambda r: r[name])


# --- files ---------------------------------------------------------------------------------------
def _csv_line(row: list[str]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(row)
    return buf.getvalue()


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _read_completed(study: Study, path: Path, retry_failed: bool) -> dict[int, list[str]]:
    """Complete rows of an earlier run that belong to this study (case -> row)."""
    text = path.read_text()
    if not text.endswith("\n"):   # interrupted in the middle of a row
        text = text[: text.rfind("\n") + 1]
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return {}
    if rows[0] != study.header:
        raise ScenarioError("--resume", str(path), "-", "holds the rows of a different study (its columns differ); "
                                                        "use another --out or drop --resume and pass --overwrite")
    done: dict[int, list[str]] = {}
    width = len(study.header)
    for row in rows[1:]:
        if len(row) != width or not row[0].isdigit():
            continue
        i = int(row[0])
        if i >= len(study) or row[1: 1 + len(study.parameters)] != [format_value(v) for v in study.grid[i]]:
            raise ScenarioError("--resume", str(path), "-", f"row of case {i} has other varied values than this "
                                                            "study; use another --out")
        status = row[study.header.index("status")]
        if status == STATUS_OK or (status == STATUS_FAILED and not retry_failed):
            done[i] = row
    return done


def _read_envelopes(path: Path) -> tuple[dict[int, dict], dict[int, str]]:
    """(case -> record, case -> its line as written) of an earlier run's envelopes.jsonl."""
    out: dict[int, dict] = {}
    lines: dict[int, str] = {}
    if not path.exists():
        return out, lines
    for line in path.read_text().splitlines():
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            continue   # a line cut by an interruption
        out[int(rec["case"])] = rec
        lines[int(rec["case"])] = line + "\n"
    return out, lines


def _envelope_line(case: int, record: dict) -> str:
    return json.dumps({"case": case, **record}) + "\n"


# --- the driver ----------------------------------------------------------------------------------
def sweep(scenario: Scenario | Mapping | str | Path | None = None, vary=(), *, out: str | Path | None = None,
          workers: int | None = None, dask: str | None = None, in_flight: int | None = None, resume: bool = False,
          retry_failed: bool = False, overwrite: bool = False, progress: bool | None = None,
          figures: bool = True, on_case: Callable[[dict], None] | None = None,
          **case_options) -> SweepResult:
    """Run a parameter study; see the module docstring.

    scenario: a TOML path, TOML-shaped data, a Scenario, or None (the paper's example).
    vary: {"speed": "20:40:10", "oscillator[2].stiffness": [5e6, 6e6]} or ["speed=20:40:10", ...].
    out: folder for cases.csv & co. (None: keep everything in memory). workers: local processes
    (None or 1: in this process), or with dask="local" the size of the LocalCluster (default: the
    CPU count). dask: "local" or a scheduler address. in_flight: tasks submitted at a time (local
    workers take batches of cases, backends.batch_size; Dask a case per task).
    case_options: formulation, impulses, sigma, engine, after_exit, track, deck_limit,
    envelope_points, envelope_self_weight (see CaseOptions).
    on_case: called with each outcome as it completes, after its row is written.
    """
    options = CaseOptions(**case_options)
    study = Study(scenario, vary, options)
    if workers is not None:
        workers = number("--workers", workers, "-", integer=True, minimum=1)
    if in_flight is not None:
        in_flight = number("--in-flight", in_flight, "-", integer=True, minimum=1)
    if dask is not None:
        from .backends import _dask

        _dask()    # a clear error now if the extra is missing, before any file is touched
        if dask != "local" and workers is not None:
            raise ScenarioError("--workers", workers, "-", "sets the size of --dask local only; an existing "
                                                           "cluster has the workers it has")
    done: dict[int, list[str]] = {}
    env_records: dict[int, dict] = {}
    env_lines: dict[int, str] = {}          # the envelopes.jsonl line of each case, encoded once
    paths: dict[str, Path] = {}
    csv_fh = env_fh = None
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"study": out / "study.json", "cases": out / "cases.csv"}
        if options.envelope_points:
            paths["envelopes"] = out / "envelopes.jsonl"
        described = study.describe()
        if resume and paths["cases"].exists():
            if paths["study"].exists():
                old = json.loads(paths["study"].read_text())
                if old != described:
                    diff = [k for k in described if old.get(k) != described[k]]
                    raise ScenarioError("--resume", str(out), "-", f"holds a different study ({', '.join(diff)} "
                                                                   "differ); use another --out")
            done = _read_completed(study, paths["cases"], retry_failed)
            if options.envelope_points:
                env_records, env_lines = _read_envelopes(paths["envelopes"])
                for i in [i for i, r in done.items() if r[study.header.index("status")] == STATUS_OK]:
                    if i not in env_records:
                        del done[i]    # its envelope line was lost: run it again
        elif paths["cases"].exists() and not overwrite:
            raise ScenarioError("--out", str(out), "-", "already holds a sweep (cases.csv); pass --resume to "
                                                        "continue it or --overwrite to start again")
        if not done:   # a fresh start: no stale outputs of an earlier sweep in this folder
            for name in OUTPUT_FILES:
                (out / name).unlink(missing_ok=True)
        _atomic_write(paths["study"], json.dumps(described, indent=2) + "\n")
        _atomic_write(paths["cases"], "".join(_csv_line(r) for r in [study.header] + [done[i] for i in sorted(done)]))
        if options.envelope_points:
            keep = {i: env_records[i] for i in done if i in env_records}
            env_records = keep
            env_lines = {i: env_lines[i] for i in keep}
            _atomic_write(paths["envelopes"], "".join(env_lines[i] for i in sorted(keep)))
        csv_fh = open(paths["cases"], "a", newline="")
        env_fh = open(paths["envelopes"], "a") if options.envelope_points else None

    todo = [i for i in range(len(study)) if i not in done]
    tasks = ((i, study.case_data(i), options) for i in todo)
    if dask is not None:
        from .backends import dask as backend

        outcomes = backend(tasks, run_case, dask, workers, in_flight, cases=len(todo))
    elif workers is not None and workers > 1:
        from .backends import processes

        outcomes = processes(tasks, run_case, workers, in_flight, cases=len(todo))
    else:
        from .backends import serial

        outcomes = serial(tasks, run_case)
    preload = None
    if out is not None and figures:   # matplotlib loads in a thread while the cases run, not after them
        import threading

        from ...outputs.parallel_figures import preload as _preload_figures

        preload = threading.Thread(target=_preload_figures, name="movosc-figures-preload", daemon=True)
        preload.start()
    show = sys.stderr.isatty() if progress is None else progress
    bar = None
    if show:
        from tqdm import tqdm

        bar = tqdm(total=len(study), initial=len(done), unit="case", desc="sweep", dynamic_ncols=True)
    table = dict(done)
    ran = 0
    try:
        for outcome in outcomes:
            i = outcome["case"]
            if outcome["status"] == STATUS_FAILED and outcome.get("parameter") in RUN_OPTIONS:
                # a run option (not a case value) is refused: every case would fail the same way
                raise ScenarioError(outcome["parameter"], getattr(options, outcome["parameter"]), "-",
                                    outcome["error"].split(": ", 2)[-1])
            if outcome["status"] == STATUS_OK and outcome.get("envelope") is not None:
                env_records[i] = outcome["envelope"]
                env_lines[i] = outcome.get("envelope_line") or _envelope_line(i, outcome["envelope"])
                if env_fh is not None:
                    env_fh.write(env_lines[i])
                    env_fh.flush()
            row = study.row(outcome)
            table[i] = row
            ran += 1
            if csv_fh is not None:
                csv_fh.write(_csv_line(row))
                csv_fh.flush()
            if bar is not None:
                bar.update(1)
            if on_case is not None:
                on_case(outcome)
    finally:
        outcomes.close()
        if bar is not None:
            bar.close()
        for fh in (csv_fh, env_fh):
            if fh is not None:
                fh.close()

    result = SweepResult(study, [table[i] for i in sorted(table)], ran=ran, skipped=len(done))
    if out is not None:
        _atomic_write(paths["cases"], "".join(_csv_line(r) for r in [study.header] + result.table))
        if env_fh is not None:
            _atomic_write(paths["envelopes"], "".join(env_lines[i] for i in sorted(env_records)))
    if options.envelope_points and env_records:
        try:
            result.envelope = env_mod.combine([(i, env_mod.Envelope.from_record(r))
                                               for i, r in sorted(env_records.items())])
        except ValueError as exc:
            result.notes.append(f"no envelope over the sweep: {exc}")
    if out is not None:
        if result.envelope is not None:
            paths["envelope"] = result.envelope.write_csv(out / "envelope.csv")
        if figures:
            if preload is not None:
                preload.join()
            from . import plots as sweep_plots

            paths.update(sweep_plots.standard_figures(result, out))
    result.paths = paths
    return result
