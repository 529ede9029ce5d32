"""``trajscale tune``: a multi-objective search (Optuna) over the scaler's settings for the shortest
motion with the smallest error, under hard constraints, optionally robust (each trial scored by
its worst case over a grid of unknowns); the study lives in a journal file, so a rerun resumes."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import re
import signal
import sys
import threading
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

from trajscale import backends, files, options, stretched, unknowns
from trajscale import journal as journals
from trajscale import scenario as scenarios
from trajscale._core import SCALER_KEYS
from trajscale.backends import Backend
from trajscale.extras import require
from trajscale.locks import folder_lock
from trajscale.output import dumps, open_folder, write_atomic
from trajscale.results import settings_columns, write_table
from trajscale.scenario import Scenario, ScenarioError
from trajscale.sweep import pareto_front

#: The metrics of a simulation that objectives and constraints may name (all minimized).
METRICS = options.FIGURES
STUDY_NAME = "trajscale-tune"
#: Exit status after a Ctrl-C (the shell's convention for SIGINT).
INTERRUPTED = 130
#: Most trials of a study (each is a journal record and a point of the sampler's model).
MAX_TRIALS = 1_000_000
#: Most trials asked together.
MAX_BATCH = 100_000


class SpecError(ScenarioError):
    """A ``--space``, ``--constraint`` or other option of ``tune`` is invalid; ``field`` is the
    spec, ``file`` the option."""


def _spec_error(option: str, spec: str, message: str) -> SpecError:
    error = SpecError(options.one_line(f"{option} `{spec}`: {message}"))
    error.field, error.file = spec, option
    return error


@dataclass(frozen=True)
class Dimension:
    """One setting's range: ``low..high`` (log-uniform if ``log``; integers ``step`` apart if
    ``step``, a whole-number setting) or one of ``choices``. ``key`` is an override key of the
    scenario (a key path, or a key of ``[scaler]``)."""

    key: str
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    choices: tuple[Any, ...] = ()
    step: int | None = None
    spec: str = field(default="", compare=False)  # as the user wrote it, for messages
    parsed: options.Range | None = field(default=None, compare=False)  # the range as parsed (None: a list)

    def distribution(self) -> Any:
        """The Optuna distribution of this range."""
        import optuna

        if self.choices:
            return optuna.distributions.CategoricalDistribution(self.choices)
        if self.step is not None:
            return optuna.distributions.IntDistribution(int(self.low), int(self.high), log=self.log, step=self.step)
        return optuna.distributions.FloatDistribution(self.low, self.high, log=self.log)

    def fingerprint(self) -> list[Any]:
        """What a resumed study's range must be (a whole-number one with its step)."""
        return [self.key, self.low, self.high, self.log, list(self.choices), *([self.step] if self.step is not None else [])]


def parse_space(specs: Iterable[str]) -> dict[str, Dimension]:
    """``KEY=lo:hi`` (uniform), ``KEY=lo:hi:log`` (log-uniform), ``KEY=lo:hi:n`` (one of the n
    values evenly spaced, ``lo:hi:n:log`` geometrically: the range grammar of
    :mod:`trajscale.options`) or ``KEY=a,b,c`` (one of; ``none`` removes the key, e.g.
    ``rate_slew=none,2``) → the range per key. The form is checked here, the values against a
    scenario by :func:`check_space` (which also makes a range over a whole-number setting draw
    integers); every error names the spec."""
    space: dict[str, Dimension] = {}
    for spec in specs:
        key, sep, text = (part.strip() for part in spec.partition("="))
        if not sep or not text or not key:
            raise _spec_error("--space", spec, "expected KEY=lo:hi, KEY=lo:hi:log, KEY=lo:hi:n or KEY=a,b,c")
        if key in space:
            raise _spec_error("--space", spec, f"`{key}` is given twice")
        space[key] = _range(spec, key, text) if options.is_range(text) else _choices(spec, key, text)
    if not space:
        raise _spec_error("--space", "", "give at least one KEY=range")
    return space


def check_space(scenario: Scenario, run: str, space: dict[str, Dimension]) -> dict[str, Dimension]:
    """Each range's ends (or each choice) against the scenario's schema. A value is refused only
    if it is invalid both with the run's other settings as they are and with every end of every
    other range (``e1=0.1:10`` with ``e2=0.5:10`` is fine: trials that draw e1 ≥ e2 fail on their
    own); the error names the spec and says why (a fraction for a whole number, too). Returns the
    space with each range over a whole-number setting drawing integers (:func:`_integers`)."""
    ends = _ends(space)
    checked = {}
    for dimension in space.values():
        resolved = [_resolved(scenario, run, dimension, value, ends) for value in ends[dimension.key]]
        checked[dimension.key] = _integers(dimension) if _is_whole(resolved[0], dimension.key) else dimension
    return checked


def _ends(space: dict[str, Dimension]) -> dict[str, tuple[Any, ...]]:
    """Each range's ends (or its choices), by key."""
    return {d.key: d.choices or (d.low, d.high) for d in space.values()}


def _rows(key: str, value: Any, ends: dict[str, tuple[Any, ...]]) -> list[dict[str, Any]]:
    """The overrides ``key = value`` is tried with: alone, then with each end of each other range."""
    return [{key: value}, *({key: value, other: end} for other in ends if other != key for end in ends[other])]


def _resolved(scenario: Scenario, run: str, dimension: Dimension, value: Any, ends: dict[str, tuple[Any, ...]]) -> dict[str, Any]:
    """The resolved settings of the first row of :func:`_rows` that is valid; else the first
    row's error, naming the spec."""
    errors = []
    for row in _rows(dimension.key, value, ends):
        try:
            (text,) = scenario.check(run, [row])
            return json.loads(text)
        except ScenarioError as err:
            errors.append(err)
    raise _spec_error("--space", dimension.spec, str(errors[0]).removeprefix(f"{scenario.source}: "))


def _is_whole(settings: dict[str, Any], key: str) -> bool:
    """Whether ``key`` is a whole-number setting: the scenario crate's settings hold it as an
    integer (a count or a seed; every other number is a float there, written ``1.0``)."""
    value: Any = settings
    for part in SCALER_KEYS.get(key, key).split("."):
        value = value.get(part) if isinstance(value, dict) else None
    return isinstance(value, int) and not isinstance(value, bool)


def _integers(dimension: Dimension) -> Dimension:
    """``dimension`` over a whole-number setting: ``lo:hi`` (``:log``) draws integers (Optuna's
    ``suggest_int``), ``lo:hi:n`` the n values as integers a step apart; ``lo:hi:n:log`` and a
    list stay one of their values (each checked whole by :func:`check_space`)."""
    r = dimension.parsed
    if r is None or (r.count is not None and (r.log or r.count == 1)):
        return dimension
    step = 1.0 if r.count is None else (r.high - r.low) / (r.count - 1)
    if not step.is_integer():  # then a value is a fraction, refused by check_space already
        return dimension
    return replace(dimension, low=r.low, high=r.high, log=r.log, choices=(), step=int(step))


def _range(spec: str, key: str, text: str) -> Dimension:
    try:
        r = options.parse_range(text)
    except ValueError as err:
        raise _spec_error("--space", spec, str(err)) from None
    if r.count is not None:
        return Dimension(key, choices=tuple(r.values()), spec=spec, parsed=r)
    return Dimension(key, r.low, r.high, log=r.log, spec=spec, parsed=r)


def _choices(spec: str, key: str, text: str) -> Dimension:
    values = tuple(options.scalar(v.strip()) for v in text.split(","))
    if len(set(values)) != len(values):
        raise _spec_error("--space", spec, "a value is given twice")
    return Dimension(key, choices=values, spec=spec)


@dataclass(frozen=True)
class Constraint:
    """``metric <= bound`` or ``metric >= bound``, on the worst case over the unknowns."""

    metric: str
    op: str
    bound: float

    def violation(self, value: float) -> float:
        """How far ``value`` is outside the bound (≤ 0: met), in the metric's unit."""
        return value - self.bound if self.op == "<=" else self.bound - value

    def worst(self, values: Sequence[float]) -> float:
        """The worst of ``values`` for this constraint."""
        return max(values) if self.op == "<=" else min(values)

    def __str__(self) -> str:
        return f"{self.metric}{self.op}{self.bound:g}"


def parse_constraint(spec: str) -> Constraint:
    """``METRIC<=VALUE`` or ``METRIC>=VALUE`` (a metric of :data:`METRICS`)."""
    match = re.fullmatch(r"\s*([a-z0-9_]+)\s*(<=|>=)\s*(\S+)\s*", spec)
    if not match:
        raise _spec_error("--constraint", spec, "expected METRIC<=VALUE or METRIC>=VALUE")
    metric, op, text = match.groups()
    if metric not in METRICS:
        raise _spec_error("--constraint", spec, f"`{metric}` is not a metric (choose from {', '.join(METRICS)})")
    try:
        bound = float(text)
    except ValueError:
        raise _spec_error("--constraint", spec, f"`{text}` is not a number") from None
    if not math.isfinite(bound):
        raise _spec_error("--constraint", spec, "the bound must be finite")
    return Constraint(metric, op, bound)


def unknowns_grid(scenario: Scenario, payloads: Sequence[float] | None = None, frictions: Sequence[float] | None = None, limit_scales: Sequence[float] | None = None) -> list[dict[str, float]]:
    """The grid of unknowns as overrides, as in ``trajscale compare``: the scenario's
    ``[unknowns]``, each list replaced by the one given (payload [kg], viscous friction of every
    revolute joint [N·m·s/rad], real torque limits / nominal)."""
    return unknowns.grid(unknowns.of_scenario(scenario, payloads, frictions, limit_scales))


@dataclass
class Problem:
    """What a study searches: a run of a scenario, the space, the objectives, the constraints and
    the points (overrides of unknowns) every trial is simulated at: one point, no overrides,
    unless robust."""

    scenario: Scenario
    run: str
    space: dict[str, Dimension]
    metric: str = "max_error_2nd_half"
    constraints: list[Constraint] = field(default_factory=list)
    points: list[dict[str, Any]] = field(default_factory=lambda: [{}])

    def settings(self) -> dict[str, Any]:
        """The run's resolved settings (every table)."""
        return scenarios.settings(self.scenario, self.run)

    def fingerprint(self) -> dict[str, Any]:
        """What a resumed study must share with the one in the journal (with the contents of the
        files the run reads)."""
        return json.loads(dumps({"settings": self.settings(), "files": self.files(), "space": [d.fingerprint() for d in self.space.values()], "metric": self.metric, "constraints": [str(c) for c in self.constraints], "points": self.points}))

    def files(self) -> dict[str, str]:
        """The digests of the files the run reads (:func:`trajscale.files.inputs`) and of those
        the space's choices name (:func:`trajscale.files.named`)."""
        ends = _ends(self.space)
        rows = (row for d in self.space.values() for value in d.choices for row in _rows(d.key, value, ends))
        return {**files.inputs(self.scenario, self.run), **files.named(self.scenario, self.run, rows)}

    def score(self, summaries: list[dict[str, Any]]) -> dict[str, Any]:
        """The worst case over the points: objectives (travel time, metric) and constraint
        violations (≤ 0 met); a run that does not finish violates a constraint of its own."""
        worst = {m: max(_finite(s[m]) for s in summaries) for m in METRICS}
        violations = {str(c): c.violation(c.worst([_finite(s[c.metric]) for s in summaries])) for c in self.constraints}
        unfinished = sum(not s["finished"] for s in summaries)
        return {"values": [worst["travel_time"], worst[self.metric]], "worst": worst, "constraints": {**violations, "unfinished": float(unfinished)}}


def _finite(value: float | None) -> float:
    """A metric the core gave as None (not finite) counts as infinitely bad."""
    return math.inf if value is None else value


def evaluate(problem: Problem, params_list: Sequence[dict[str, Any]], backend: Backend, points: list[dict[str, Any]] | None = None) -> list[dict[str, Any]]:
    """Scores each parameter set at every point (default: the problem's): the simulations of all
    of them go to ``backend`` together. A set whose settings the core rejects (e1 ≥ e2, ...) or
    whose run fails scores ``{"invalid": message}``."""
    points = problem.points if points is None else points
    count = len(params_list) * len(points)
    summaries = [r for part in backends.evaluate_chunks(problem.scenario, problem.run, params_list, points, backend=backend, count=count) for r in part]
    scores = []
    for i in range(len(params_list)):
        mine = summaries[i * len(points) : (i + 1) * len(points)]
        error = next((s["error"] for s in mine if "error" in s), None)
        scores.append({"invalid": error.removeprefix(f"{problem.scenario.source}: "), "points": mine} if error else {**problem.score(mine), "points": mine})
    return scores


def open_study(problem: Problem, journal: Path, seed: int = 0) -> Any:
    """The study in ``journal`` (created, or resumed if it is one of the same problem). Trials an
    earlier run left running (it was killed) are marked failed and their parameters queued again."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    journals.repair(journal)
    try:
        # The folder's lock (locks.folder_lock) keeps other processes out: no lock file of Optuna's.
        storage = JournalStorage(JournalFileBackend(str(journal), lock_obj=_HeldLock()))
        study = optuna.create_study(storage=storage, study_name=STUDY_NAME, directions=["minimize", "minimize"], load_if_exists=True)
        stored = study.user_attrs.get("problem")
        _check_trials(study, journal)
        wanted = problem.fingerprint()
        if stored is None:
            study.set_user_attr("problem", wanted)
        elif stored != wanted:
            raise _spec_error("--out", str(journal.parent), f"holds a study of another problem ({_difference(stored, wanted)}); use another --out")
        for trial in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
            study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
            study.enqueue_trial(trial.params)
    except SpecError:
        raise
    except Exception as err:  # Optuna's reader raises whatever a damaged line makes it raise
        reason = " ".join(str(err).split())[:200] or type(err).__name__
        raise _spec_error("--out", str(journal), f"is not a readable study journal ({reason}); remove it or use another --out") from None
    # a resumed run draws other random numbers than the first one did
    study.sampler = optuna.samplers.TPESampler(seed=seed + len(study.get_trials(deepcopy=False)), multivariate=True)
    return study


def _difference(stored: Any, wanted: dict[str, Any]) -> str:
    """What differs between a stored study's problem and the wanted one, for the refusal: the
    files by name, as ``sweep`` does."""
    differ = [k for k in wanted if not isinstance(stored, dict) or stored.get(k) != wanted[k]]
    if differ == ["files"]:
        return files.changed(stored["files"] if isinstance(stored["files"], dict) else {}, wanted["files"])
    return f"{', '.join(differ)} differ"


def _check_trials(study: Any, journal: Path) -> None:
    """Every scored trial of the journal has what the outputs read (two objective values, the
    worst case of every metric, the points); else a SpecError naming the trial."""
    import optuna

    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
        worst, points = t.user_attrs.get("worst"), t.user_attrs.get("points")
        metrics_ok = isinstance(worst, dict) and all(isinstance(worst.get(m), (int, float, type(None))) for m in METRICS)
        if not (metrics_ok and isinstance(points, list) and t.values is not None and len(t.values) == 2):
            raise _spec_error("--out", str(journal), f"trial {t.number} is not a scored trial of trajscale tune; remove the journal or use another --out")


class _HeldLock:
    """Optuna's journal lock when the folder's lock is held already: nothing to do."""

    def acquire(self) -> bool:
        return True

    def release(self) -> None:
        pass


def counted(study: Any) -> list[Any]:
    """The trials that count against the budget: scored ones and those with invalid settings
    (not those an interruption cut short)."""
    import optuna

    State = optuna.trial.TrialState
    return [t for t in study.get_trials(deepcopy=False) if t.state == State.COMPLETE or (t.state == State.FAIL and "invalid" in t.user_attrs)]


def run_trials(study: Any, problem: Problem, trials: int, backend: Backend, *, batch: int = 4, progress: bool = True, fail_fast: bool = False) -> bool:
    """Runs trials until ``trials`` count, ``batch`` at a time (their simulations go to the
    backend together, a slice of at most one chunk at a time). Ctrl-C stops within the slice in
    flight, whose trials are told failed (not counted; a rerun draws new ones); a second one
    raises KeyboardInterrupt. With ``fail_fast``, stops after the slice holding the first failed
    trial. Returns False if interrupted."""
    import optuna
    from tqdm import tqdm

    distributions = {k: d.distribution() for k, d in problem.space.items()}
    per_slice = max(1, backend.chunk_size() // max(1, len(problem.points)))
    with _StopOnInterrupt() as interrupt, tqdm(total=trials, initial=min(len(counted(study)), trials), desc="tune", unit="trial", disable=not progress, leave=False) as bar:
        while not interrupt.stopped and (left := trials - len(counted(study))) > 0:
            size = min(batch, left)
            for start in range(0, size, per_slice):
                if interrupt.stopped:
                    break
                asked = [study.ask(distributions) for _ in range(min(per_slice, size - start))]
                try:
                    with interrupt.raising():
                        scores = evaluate(problem, [t.params for t in asked], backend)
                except KeyboardInterrupt:
                    if not interrupt.stopped:
                        raise
                    for trial in asked:  # cut short: failed, and not counted
                        study.tell(trial, state=optuna.trial.TrialState.FAIL)
                    break
                for trial, score in zip(asked, scores):
                    _tell(study, trial, score)
                bar.update(len(asked))
            if fail_fast and failed_trials(study):
                break
            front = feasible_front(study)
            bar.set_postfix(front=len(front), best=f"{front[0]['travel_time']:.3f}s" if front else "-")
    return not interrupt.stopped


def _tell(study: Any, trial: Any, score: dict[str, Any]) -> None:
    """Records a trial's score (or its invalid settings) in the study."""
    import optuna

    if "invalid" in score:
        trial.set_user_attr("invalid", score["invalid"])
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        return
    for key in ("worst", "points"):
        trial.set_user_attr(key, score[key])
    for name, violation in score["constraints"].items():
        trial.set_constraint(name, violation)
    study.tell(trial, score["values"])


class _StopOnInterrupt:
    """Turns the first Ctrl-C into a request to stop (``stopped``; inside :meth:`raising` it also
    raises KeyboardInterrupt, to cut the simulations in flight short) and a second into
    KeyboardInterrupt; only in the main thread (signal handlers live there)."""

    def __enter__(self) -> "_StopOnInterrupt":
        self.stopped = False
        self.previous = None
        self._raise = False
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._handle)
        return self

    @contextlib.contextmanager
    def raising(self) -> Iterator[None]:
        """A block in which the first Ctrl-C raises too."""
        self._raise = True
        try:
            yield
        finally:
            self._raise = False

    def _handle(self, signum: int, frame: Any) -> None:
        if self.stopped:
            raise KeyboardInterrupt
        self.stopped = True
        print("\ntune: stopping (Ctrl-C again to stop at once)", file=sys.stderr)
        if self._raise:
            raise KeyboardInterrupt

    def __exit__(self, *exc: Any) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)


def trial_rows(study: Any) -> list[dict[str, Any]]:
    """One row per scored trial: its number, parameters, worst-case metrics, feasibility."""
    import optuna

    rows = []
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
        feasible = all(v <= 0 for v in t.constraints.values())
        # ``finished`` is what :func:`pareto_front` filters on: here, feasible
        rows.append({"trial": t.number, "params": dict(t.params), **{m: _finite(v) for m, v in t.user_attrs["worst"].items()}, "feasible": feasible, "finished": feasible})
    return rows


def feasible_front(study: Any) -> list[dict[str, Any]]:
    """The feasible trials no other feasible trial beats in both objectives, by travel time."""
    metric = study.user_attrs["problem"]["metric"]
    return pareto_front(trial_rows(study), y=metric)


def choose(front: list[dict[str, Any]], metric: str, constrained: bool) -> dict[str, Any] | None:
    """The chosen trial of the front: with constraints the shortest motion (they bound the error);
    without, the knee (closest to the ideal point, each objective scaled to the front's range)."""
    if not front or constrained:
        return front[0] if front else None

    def scaled(r: dict[str, Any], key: str) -> float:
        lo, hi = min(f[key] for f in front), max(f[key] for f in front)
        return (r[key] - lo) / (hi - lo) if hi > lo else 0.0

    return min(front, key=lambda r: math.hypot(scaled(r, "travel_time"), scaled(r, metric)))


def chosen_tables(settings: dict[str, Any], params: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The tables to paste into a scenario: the run's whole ``[scaler]`` table with the chosen
    values, and any other tuned key path in its own table."""
    tables: dict[str, dict[str, Any]] = {"scaler": {k: v for k, v in settings["scaler"].items() if not isinstance(v, dict) and v is not None}}
    tables["scaler.policy"] = dict(settings["scaler"]["policy"])
    for key, value in params.items():
        path = SCALER_KEYS.get(key, key).split(".")
        table = tables.setdefault(".".join(path[:-1]), {})
        if value is None:
            table.pop(path[-1], None)
        else:
            table[path[-1]] = value
    return tables


def toml_tables(tables: dict[str, dict[str, Any]], comment: str) -> str:
    """TOML text of ``{table: {key: value}}`` (numbers, strings, bools) under ``# comment``."""
    lines = [f"# {line}" for line in comment.splitlines()]
    for name, table in tables.items():
        lines += ["", f"[{name}]", *(f"{key} = {_toml(value)}" for key, value in table.items())]
    return "\n".join(lines) + "\n"


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(float(value))


def simulation_rows(problem: Problem, study: Any) -> list[dict[str, Any]]:
    """One row per simulation of every scored trial: trial, point, every setting (by key path),
    every metric; one row per trial whose settings were invalid, with its error."""
    import optuna

    base = settings_columns(problem.settings())
    rows = []
    for t in study.get_trials(deepcopy=False):
        settings = {**base, **settings_columns(t.params)}
        if t.state == optuna.trial.TrialState.COMPLETE:
            for i, (point, summary) in enumerate(zip(problem.points, t.user_attrs["points"])):
                rows.append({"trial": t.number, "point": i, **settings, **point, **summary})
        elif "invalid" in t.user_attrs:
            rows.append({"trial": t.number, "point": None, **settings, "error": t.user_attrs["invalid"]})
    return rows


def run(
    scenario: str | Scenario,
    space: dict[str, Dimension],
    out: str | Path,
    *,
    trials: int = 100,
    run_name: str | None = None,
    metric: str = options.DEFAULT_METRIC,
    constraints: Sequence[Constraint] = (),
    robust: bool = False,
    unknowns: list[dict[str, Any]] | None = None,
    batch: int = 4,
    seed: int = 0,
    backend: Backend | None = None,
    progress: bool = True,
    echo: bool = True,
    force: bool = False,
    fail_fast: bool = False,
) -> dict[str, Any]:
    """Tunes ``space`` on ``run_name`` (default: the scenario's first error-based run) for
    ``trials`` trials, resuming the study in ``OUT/study.journal``. Writes ``simulations`` and
    ``trials`` (Parquet and CSV), the Pareto front (``pareto.csv``, ``pareto.parquet``,
    ``pareto.png``), the chosen settings (``scaler.toml``), their check run over ``unknowns``
    (``check.parquet``, ``check.csv``) and ``tune.json``; the front's points beside the plan
    stretched to their travel times, and the stretched curve. ``unknowns`` (overrides; default:
    the scenario's ``[unknowns]`` grid, :func:`unknowns_grid`) is the grid of the robust score and
    of the check run. A trial whose settings the core rejects, or whose run fails, is recorded
    with its error (``failed`` in ``tune.json``); ``fail_fast`` stops after the first. Returns
    what ``tune.json`` holds, plus ``interrupted``."""
    for module in ("optuna", "pyarrow"):
        require(module, "tune", "trajscale tune")
    if metric not in options.METRICS:
        raise _spec_error("--metric", metric, f"choose from {', '.join(options.METRICS)}")
    if trials < 1 or batch < 1:
        raise _spec_error("--trials" if trials < 1 else "--batch", str(min(trials, batch)), "must be at least 1")
    if trials > MAX_TRIALS or batch > MAX_BATCH:
        option, value, most = ("--trials", trials, MAX_TRIALS) if trials > MAX_TRIALS else ("--batch", batch, MAX_BATCH)
        raise _spec_error(option, str(value), f"must be at most {most}")
    loaded = scenario if isinstance(scenario, Scenario) else scenarios.load(scenario)
    run_name = run_name or next((n for n in loaded.runs if loaded.timing(n) in ("error", "nearest")), None)
    if run_name is None or run_name not in loaded.runs or loaded.timing(run_name) not in ("error", "nearest"):
        raise _spec_error("--run", str(run_name), f"is not an error-based run of {loaded.source} (runs: {', '.join(loaded.runs)})")
    space = check_space(loaded, run_name, space)
    unknowns = unknowns or unknowns_grid(loaded)
    problem = Problem(loaded, run_name, dict(space), metric, list(constraints), unknowns if robust else [{}])
    backend = backend or Backend()
    folder = open_folder(out, force=force, command="tune")
    with folder_lock(folder, "tune"):
        study = open_study(problem, folder / "study.journal", seed)
        finished = run_trials(study, problem, trials, backend, batch=batch, progress=progress, fail_fast=fail_fast)
        # after a Ctrl-C only what needs no simulation: the chosen settings' check waits for the rerun
        report = write_outputs(study, problem, folder, unknowns, backend, simulate=finished)
    report["interrupted"] = not finished
    if echo:
        _echo(report, folder)
    return report


def write_outputs(study: Any, problem: Problem, out: Path, unknowns: list[dict[str, Any]], backend: Backend, *, simulate: bool = True) -> dict[str, Any]:
    """Every output file of a study (without ``simulate``: none that needs a simulation, the
    reference, the check run and the figure); returns the summary written to ``tune.json``."""
    title = f"{problem.scenario.name}/{problem.run}"
    rows = trial_rows(study)
    front = pareto_front(rows, y=problem.metric)
    chosen = choose(front, problem.metric, bool(problem.constraints))
    write_table(simulation_rows(problem, study), out / "simulations")
    write_table([_flat_trial(r) for r in rows], out / "trials")
    write_table([_flat_trial(r) for r in front], out / "pareto")
    reference, check = (evaluate(problem, [{}], backend)[0] if simulate else {}), None
    if chosen is not None:
        if simulate:
            (checked,) = evaluate(problem, [chosen["params"]], backend, points=unknowns)
            check = {k: checked[k] for k in ("worst", "constraints")} if "invalid" not in checked else {"invalid": checked["invalid"]}
            check["meets_constraints"] = "invalid" not in checked and all(v <= 0 for v in checked["constraints"].values())
            write_table([{**p, **stretched.with_status(s)} for p, s in zip(unknowns, checked["points"])], out / "check")
        robust = f"robust over {len(problem.points)} unknowns" if len(problem.points) > 1 else "nominal"
        comment = f"trajscale tune {title}: {len(counted(study))} trials, {robust}, constraints: {', '.join(map(str, problem.constraints)) or 'none'}\n" f"worst case: travel {chosen['travel_time']:.3f} s, {problem.metric} {chosen[problem.metric]:.3f} {problem.scenario.unit(problem.run)}"
        write_atomic(out / "scaler.toml", toml_tables(chosen_tables(problem.settings(), chosen["params"]), comment))
    # the stretched twins and curve are simulations too: after a Ctrl-C they wait for the rerun
    twins = _stretched_front(study, problem, front, backend) if simulate else [None] * len(front)
    times = [r["travel_time"] for r in rows if math.isfinite(r["travel_time"])]
    curve = stretched.curve(problem.scenario, problem.run, min(times), max(times), problem.points, metric=problem.metric, backend=backend) if simulate and times else []
    report = {
        "run": title,
        "trials": len(counted(study)),
        "failed": failed_trials(study),
        "front": [{**_flat_trial(r), f"stretched_{problem.metric}": twin} for r, twin in zip(front, twins)],
        "stretched": curve,
        "chosen": _flat_trial(chosen) if chosen else None,
        "reference": {k: reference.get(k) for k in ("worst", "constraints", "invalid") if k in reference},
        "check": check,
        "metric": problem.metric,
        "constraints": [str(c) for c in problem.constraints],
        "points": len(problem.points),
        "unit": problem.scenario.unit(problem.run),
    }
    write_atomic(out / "tune.json", dumps(report, indent=1) + "\n")
    if simulate:
        _figure(rows, front, chosen, report, out / "pareto.png")
    return report


def failed_trials(study: Any) -> list[dict[str, Any]]:
    """The trials whose settings the core rejected or whose run failed, with the error."""
    return [{"trial": t.number, "params": dict(t.params), "error": t.user_attrs["invalid"]} for t in study.get_trials(deepcopy=False) if "invalid" in t.user_attrs]


def _stretched_front(study: Any, problem: Problem, front: list[dict[str, Any]], backend: Backend) -> list[float | None]:
    """Per front point, the worst ``metric`` over the problem's points of the plan stretched to
    the trial's travel time at each point (None if a twin did not run); one batch of runs."""
    trials = {t.number: t for t in study.get_trials(deepcopy=False)}
    rows = [p for _ in front for p in problem.points]
    results = [s for r in front for s in trials[r["trial"]].user_attrs["points"]]
    twins = stretched.twins(problem.scenario, problem.run, rows, results, backend=backend)
    n = len(problem.points)
    values = [[t.get(problem.metric) for t in twins[i * n : (i + 1) * n]] for i in range(len(front))]
    return [None if any(v is None for v in mine) else max(mine) for mine in values]


def _flat_trial(row: dict[str, Any]) -> dict[str, Any]:
    return {"trial": row["trial"], **row["params"], **{k: row[k] for k in (*METRICS, "feasible")}}


def _figure(rows: list[dict[str, Any]], front: list[dict[str, Any]], chosen: dict[str, Any] | None, report: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metric = report["metric"]
    fig, ax = plt.subplots(figsize=(7, 5))
    for feasible, color, label in ((True, "tab:blue", "feasible trials"), (False, "0.7", "infeasible trials")):
        picked = [r for r in rows if r["feasible"] == feasible]
        ax.scatter([r["travel_time"] for r in picked], [r[metric] for r in picked], s=8, color=color, alpha=0.6, label=label)
    ax.plot([r["travel_time"] for r in front], [r[metric] for r in front], "-o", color="tab:red", ms=4, label="Pareto front (feasible)")
    drawn = [c for c in report["stretched"] if c[metric] is not None]
    ax.plot([c["travel_time"] for c in drawn], [c[metric] for c in drawn], "--", color="0.3", label="the plan stretched (no feedback)")
    twins = [(r["travel_time"], r[f"stretched_{metric}"]) for r in report["front"] if r[f"stretched_{metric}"] is not None]
    if twins:
        ax.plot(*zip(*twins), "x", color="0.3", ms=6, label="stretched to each front point's time")
    ref = report["reference"].get("worst")
    if ref:
        ax.plot(ref["travel_time"], ref[metric], "k*", ms=12, label="the scenario's settings")
    if chosen:
        ax.plot(chosen["travel_time"], chosen[metric], "o", mfc="none", mec="tab:green", ms=14, mew=2, label="chosen")
    for c in report["constraints"]:
        name, bound = re.split(r"<=|>=", c)
        if name == metric:
            ax.axhline(float(bound), color="tab:green", ls="--", lw=1, label=c)
    worst = " (worst case over the unknowns)" if report["points"] > 1 else ""
    ax.set_xlabel(f"travel time [s]{worst}")
    ax.set_ylabel(f"{metric} [{report['unit']}]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    over = f", worst case over {report['points']} unknowns" if report["points"] > 1 else ", nominal robot"
    ax.set_title(f"trajscale tune {report['run']}: {report['trials']} trials{over}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _echo(report: dict[str, Any], out: Path) -> None:
    metric, unit = report["metric"], report["unit"]
    each = f"worst case over {report['points']} unknowns" if report["points"] > 1 else "nominal"
    print(f"{report['trials']} trials of {report['run']} ({each}); Pareto front of the feasible trials ({len(report['front'])}), beside the plan stretched to the same time:")
    for r in report["front"][:10]:
        twin = r[f"stretched_{metric}"]
        beside = f"stretched {twin:7.3f}" if twin is not None else "stretched       -"
        print(f"  travel {r['travel_time']:7.3f} s  {metric} {r[metric]:7.3f} {unit}  {beside}  trial {r['trial']}")
    ref = report["reference"]
    if ref.get("worst"):
        print(f"the scenario's settings: travel {ref['worst']['travel_time']:.3f} s, {metric} {_finite(ref['worst'][metric]):.3f} {unit}")
    if report["chosen"] is None:
        print("no feasible trial: no settings chosen (widen the space, loosen the constraints or run more trials)")
    else:
        check = report["check"]
        print(f"chosen (trial {report['chosen']['trial']}): travel {report['chosen']['travel_time']:.3f} s, {metric} {report['chosen'][metric]:.3f} {unit}")
        if check is None:
            print("check over the unknowns: not run (interrupted; the rerun runs it)")
        elif "invalid" in check:
            print(f"check over the unknowns failed: {check['invalid']}")
        else:
            print(f"check over the unknowns: worst travel {check['worst']['travel_time']:.3f} s, {metric} {_finite(check['worst'][metric]):.3f} {unit}, constraints {'met' if check['meets_constraints'] else 'NOT met'} everywhere")
    if report["interrupted"]:
        print("interrupted: the finished trials are kept in study.journal; rerun the same command to resume")
    print(f"wrote {out}/ (study.journal, simulations, trials, pareto, check: .parquet/.csv; pareto.png, scaler.toml, tune.json)")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale tune``."""
    parser = sub.add_parser("tune", help="multi-objective search (Optuna) over a run's settings, optionally robust over unknowns, beside the stretched plan (resumable)")
    parser.add_argument("scenario", help=f"a scenario TOML file, or a shipped one ({', '.join(scenarios.builtin_names())})")
    parser.add_argument("--space", action="append", required=True, metavar="KEY=RANGE", help="e1=0.1:2 (uniform), t_check=0.01:0.5:log (log-uniform), e2=5:15:3 (one of 3 values), policy=semi_constant,hyperbolic; a key of [scaler] or any key path (repeatable)")
    parser.add_argument("--constraint", action="append", default=[], metavar="METRIC<=VALUE", help="a hard constraint on the worst case, e.g. max_error_2nd_half<=3 (repeatable)")
    options.add_metric(parser, "the error objective (the other is travel_time)")
    parser.add_argument("--trials", type=int, default=100, help="trial budget of the study, counting resumed trials [default: 100]")
    parser.add_argument("--batch", type=int, default=4, help="trials asked and simulated together [default: 4]")
    parser.add_argument("--robust", action="store_true", help="score each trial by its worst case over the unknowns' grid")
    options.add_unknowns(parser, "the unknowns' grid (--robust and the check run)")
    parser.add_argument("--run", dest="run_name", help="which run to tune [default: its first error-based run]")
    parser.add_argument("--seed", type=int, default=0, help="the sampler's seed [default: 0]")
    options.add_out(parser, default=None, resumed="study.journal")
    options.add_fail_fast(parser, "trial")
    options.add_threads(parser)
    options.add_backend(parser)
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    """``trajscale tune``: 0 done; 1 if a trial or the check run failed (the count printed last)
    or no trial is feasible; 130 interrupted (resumable)."""
    space = parse_space(args.space)
    constraints = [parse_constraint(c) for c in args.constraint]
    loaded = scenarios.load(args.scenario)
    unknowns = unknowns_grid(loaded, args.payload, args.friction, args.limit_scale)
    report = run(loaded, space, args.out, trials=args.trials, run_name=args.run_name, metric=args.metric, constraints=constraints, robust=args.robust, unknowns=unknowns, batch=args.batch, seed=args.seed, backend=backends.from_args(args), progress=not args.no_progress, force=args.force, fail_fast=args.fail_fast)
    if report["interrupted"]:
        return INTERRUPTED
    failures = [f"trial {f['trial']} {f['params']}: {f['error']}" for f in report["failed"]]
    if report["check"] and "invalid" in report["check"]:
        failures.append(f"the check run of the chosen settings over the unknowns: {report['check']['invalid']}")
    for line in failures[:20]:
        print(f"trajscale tune: failed: {line}", file=sys.stderr)
    if failures:
        print(f"trajscale tune: {options.failures_line(len(failures), report['trials'] + (report['check'] is not None), 'trials and check runs')}", file=sys.stderr)
    return 1 if failures or report["chosen"] is None else 0
