"""The recipe: one YAML file describing one pipeline, loaded and checked in one place.

Unknown keys are errors everywhere. Each stage's section becomes a typed config here, so every
error a recipe alone can show is raised before any stage runs: controller entries are parsed
into their family's spec (:mod:`quadsyn.controllers`), the validate section into scenarios whose
plants, references and initial states are typed specs too (:mod:`quadsyn.scenario`), with the
cross-references between them and the files they name checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .checks import check_choice, check_file, check_float, check_keys, check_name
from .errors import QuadsynError, RecipeError
from .identify.fit import DELAY_MAX_S
from .logs.readers import FORMATS, ULOG_TOPICS
from .models.velocity import AXES, MODEL_DELAY_MAX_S
from .safe_yaml import load_yaml
from .scenario import Scenario, ValidateConfig, ValidateContext  # noqa: F401  (re-exported)
from .spec import short

TOP_KEYS = ("name", "vehicle", "simulate_log", "identify", "model", "synthesize", "validate")
IDENTIFY_KEYS = ("logs", "validation_logs", "holdout", "format", "columns", "variables", "topics",
                 "time", "structure", "filter_lambda", "delay", "delay_max_s", "refine",
                 "disturbance", "estimator", "instances")
LOG_ENTRY_KEYS = ("path", "format", "columns", "variables", "topics", "instances", "time")
ULOG_MULTI_ID_MAX = 255          # a ULog multi_id is one byte
ESTIMATORS = ("least_squares", "instrumental")
STRUCTURES = ("diagonal", "full", "second_order")


@dataclass(frozen=True)
class LogEntry:
    """One log of identify.logs / validation_logs with its own layout (recipe keys as defaults)."""

    path: Path
    format: str = "auto"
    columns: dict = field(default_factory=dict)      # csv: canonical name -> column
    variables: dict = field(default_factory=dict)    # mat: canonical name -> "var" or "var[row]"
    topics: dict = field(default_factory=dict)       # rosbag: role -> topic or {topic, frame}
    time: str = "measured"
    key: str = "identify.logs"
    explicit: tuple[str, ...] = ()                   # which mappings the entry itself gave
    instances: dict = field(default_factory=dict)    # ulog: topic name -> multi_id


@dataclass(frozen=True)
class IdentifyConfig:
    logs: tuple[Path, ...]
    validation_logs: tuple[Path, ...] = ()
    holdout: float = 0.25
    format: str = "auto"
    columns: dict = field(default_factory=dict)
    time: str = "measured"
    structure: str = "diagonal"
    filter_lambda: float = 1.0
    delay: str | dict = "auto"
    refine: str = "output_error"
    log_entries: tuple[LogEntry, ...] = ()
    validation_entries: tuple[LogEntry, ...] = ()
    variables: dict = field(default_factory=dict)
    delay_max_s: float | None = None           # None: adaptive (see identify.delays)
    disturbance: str = "gauss_markov"          # gauss_markov | spectral | none
    topics: dict = field(default_factory=dict)
    estimator: str = "least_squares"           # least_squares | instrumental
    instances: dict = field(default_factory=dict)   # ulog: topic name -> multi_id


@dataclass(frozen=True)
class ControllerEntry:
    """One ``synthesize.controllers`` entry: its family's spec, parsed at load time."""

    name: str
    type: str
    key: str                  # the recipe path, e.g. synthesize.controllers[2]
    spec: Any                 # the family's Spec instance


@dataclass(frozen=True)
class Recipe:
    path: Path
    name: str
    dx: float
    dy: float
    identify: IdentifyConfig | None
    model: Path | None
    controllers: tuple[ControllerEntry, ...]
    validate: ValidateConfig | None
    raw: dict = field(default_factory=dict, compare=False, repr=False)   # the YAML as loaded
    simulate_log: Any = None           # the simulate_log section (stages.simulate_log)

    @property
    def base_dir(self) -> Path:
        return self.path.parent

    def controller(self, name: str) -> ControllerEntry:
        for c in self.controllers:
            if c.name == name:
                return c
        raise RecipeError(f"{self.path}: no controller named '{name}'")


def _name_map(value, key: str) -> dict:
    value = value or {}
    if not isinstance(value, dict) or not all(isinstance(k, str) and isinstance(v, str)
                                              for k, v in value.items()):
        raise RecipeError(f"{key} should map canonical names to names in the file")
    return dict(value)


def _topic_map(value, key: str) -> dict:
    """role -> topic name, or -> {topic, frame} (checked further by the bag reader)."""
    value = value or {}
    ok = isinstance(value, dict) and all(
        isinstance(k, str) and (isinstance(v, str) or (isinstance(v, dict) and all(
            isinstance(x, str) for x in v.values()))) for k, v in value.items())
    if not ok:
        raise RecipeError(f"{key} should map roles (commands, odometry, pose, velocity, desired) "
                          "to topic names or {topic, frame} mappings")
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in value.items()}


def _instance_map(value, key: str) -> dict:
    """ULog topic name -> the multi_id of the instance to read (an integer 0..255)."""
    value = value or {}
    if not isinstance(value, dict):
        raise RecipeError(f"{key} should map ULog topic names to instance numbers (multi_id), "
                          f"e.g. {{vehicle_local_position: 0}}, but is {short(value)}")
    out = {}
    for name, want in value.items():
        if name not in ULOG_TOPICS:
            raise RecipeError(f"{key}: unknown topic '{short(name)}' (quadsyn reads "
                              f"{', '.join(ULOG_TOPICS)})")
        if isinstance(want, bool) or not isinstance(want, int) or \
                not 0 <= want <= ULOG_MULTI_ID_MAX:
            raise RecipeError(f"{key}.{name} should be an instance number (multi_id, an integer "
                              f"0..{ULOG_MULTI_ID_MAX}) but is {short(want)}")
        out[name] = want
    return out


def _log_entries(value, key: str, base: Path, defaults: dict) -> tuple[LogEntry, ...]:
    """Each entry a path or a mapping {path, format, columns | variables | topics | instances,
    time}."""
    if isinstance(value, (str, dict)):
        value = [value]
    if not isinstance(value, list):
        raise RecipeError(f"{key} should be a list of file paths or log mappings but is {value!r}")
    out = []
    for i, v in enumerate(value):
        k = f"{key}[{i}]"
        if isinstance(v, str):
            v = {"path": v}
        v = check_keys(v, k, LOG_ENTRY_KEYS, required=("path",))
        if not isinstance(v["path"], str):
            raise RecipeError(f"{k}.path should be a file path but is {v['path']!r}")
        e = {**defaults, **v}
        explicit = tuple(m for m in ("columns", "variables", "topics", "instances") if m in v)
        if len(explicit) > 1:
            raise RecipeError(f"{k}: give one of columns (csv), variables (mat), topics "
                              f"(rosbag) or instances (ulog), not {' and '.join(explicit)}")
        path = Path(v["path"])
        path = path if path.is_absolute() else base / path
        check_file(path, f"{k}.path", "a flight log", folder_ok=True)   # ROS 2 bags are folders
        out.append(LogEntry(
            path=path,
            format=check_choice(e.get("format", "auto"), f"{k}.format", FORMATS),
            columns=_name_map(e.get("columns"), f"{k}.columns"),
            variables=_name_map(e.get("variables"), f"{k}.variables"),
            topics=_topic_map(e.get("topics"), f"{k}.topics"),
            instances=_instance_map(e.get("instances"), f"{k}.instances"),
            time=check_choice(e.get("time", "measured"), f"{k}.time", ("measured", "nominal")),
            key=k, explicit=explicit))
    return tuple(out)


def _identify(d, base: Path) -> IdentifyConfig:
    d = check_keys(d, "identify", IDENTIFY_KEYS, required=("logs",))
    defaults = {k: d[k] for k in ("format", "columns", "variables", "topics", "instances", "time")
                if k in d}
    for k in ("columns", "variables"):
        _name_map(d.get(k), f"identify.{k}")
    _topic_map(d.get("topics"), "identify.topics")
    instances = _instance_map(d.get("instances"), "identify.instances")
    entries = _log_entries(d["logs"], "identify.logs", base, defaults)
    ventries = _log_entries(d.get("validation_logs", []), "identify.validation_logs", base,
                            defaults)
    delay_max = d.get("delay_max_s")
    if delay_max is not None:
        delay_max = check_float(delay_max, "identify.delay_max_s", positive=True,
                                maximum=MODEL_DELAY_MAX_S,
                                why="s; the delay search grid and the predictor's history "
                                    "grow with it")
    delay = d.get("delay", "auto")
    if isinstance(delay, dict):
        delay = check_keys(delay, "identify.delay", AXES, required=AXES)
        delay = {a: check_float(delay[a], f"identify.delay.{a}", nonnegative=True,
                                maximum=delay_max or DELAY_MAX_S, why="identify.delay_max_s")
                 for a in AXES}
    else:
        check_choice(delay, "identify.delay", ("auto", "none"))
    columns = d.get("columns") or {}
    if not isinstance(columns, dict) or not all(isinstance(v, str) for v in columns.values()):
        raise RecipeError("identify.columns should map canonical names to column names")
    estimator = check_choice(d.get("estimator", "least_squares"), "identify.estimator",
                             ESTIMATORS)
    if estimator == "instrumental" and d.get("structure", "diagonal") != "diagonal":
        raise RecipeError("identify.estimator: instrumental is implemented for structure "
                          f"diagonal, not {d.get('structure')}")
    holdout = check_float(d.get("holdout", 0.25), "identify.holdout", minimum=0.05,
                          why="a held-out tail needs samples to validate on")
    if holdout >= 0.9:
        raise RecipeError(f"identify.holdout should be a fraction below 0.9 but is {holdout:g}")
    return IdentifyConfig(
        logs=tuple(e.path for e in entries),
        validation_logs=tuple(e.path for e in ventries),
        holdout=holdout,
        format=check_choice(d.get("format", "auto"), "identify.format", FORMATS),
        columns=dict(columns),
        time=check_choice(d.get("time", "measured"), "identify.time", ("measured", "nominal")),
        structure=check_choice(d.get("structure", "diagonal"), "identify.structure", STRUCTURES),
        filter_lambda=check_float(d.get("filter_lambda", 1.0), "identify.filter_lambda",
                                  positive=True, maximum=100.0,
                                  why="rad/s: the filter must stay well below a log's sampling "
                                      "rate"),
        delay=delay,
        refine=check_choice(d.get("refine", "output_error"), "identify.refine",
                            ("output_error", "none")),
        log_entries=entries, validation_entries=ventries,
        variables=_name_map(d.get("variables"), "identify.variables"),
        delay_max_s=delay_max,
        disturbance=check_choice(d.get("disturbance", "gauss_markov"), "identify.disturbance",
                                 ("gauss_markov", "spectral", "none")),
        topics=_topic_map(d.get("topics"), "identify.topics"),
        estimator=estimator, instances=instances)


def _controllers(d, dx: float, dy: float, base: Path | None = None
                 ) -> tuple[ControllerEntry, ...]:
    from .controllers import REGISTRY, LoadContext  # registers every family
    d = check_keys(d, "synthesize", ("controllers",), required=("controllers",))
    entries = d["controllers"]
    if not isinstance(entries, list) or not entries:
        raise RecipeError("synthesize.controllers should be a non-empty list")
    earlier: dict[str, str] = {}
    out = []
    for i, c in enumerate(entries):
        key = f"synthesize.controllers[{i}]"
        if not isinstance(c, dict):
            raise RecipeError(f"{key} should be a mapping with name and type")
        for k in ("name", "type"):
            if k not in c:
                raise RecipeError(f"{key}: missing required key '{k}'")
        name = check_name(c["name"], f"{key}.name")
        if name in earlier:
            raise RecipeError(f"{key}.name: controller name '{name}' is used twice")
        family = REGISTRY[check_choice(c["type"], f"{key}.type", sorted(REGISTRY))]
        spec = family.spec.parse(c, key, LoadContext(dx, dy, dict(earlier), base))
        earlier[name] = family.type
        out.append(ControllerEntry(name, family.type, key, spec))
    return tuple(out)


def load_recipe(path, identify_logs=None, simulate_log_only: bool = False) -> Recipe:
    """Read and check a recipe file; every error names the file and the key.

    ``identify_logs`` (``quadsyn identify --log``) replaces the recipe's ``identify.logs``
    before it is checked, so the logs that will be read are the ones checked.
    ``simulate_log_only`` (``quadsyn simulate-log``) checks only what writing the simulated log
    needs (the other stages may read the log it is about to write).
    """
    path = Path(path)
    data = load_yaml(path, RecipeError)
    if simulate_log_only and isinstance(data, dict):
        data = {k: v for k, v in data.items() if k in ("name", "vehicle", "model", "simulate_log")}
    if identify_logs and isinstance(data, dict) and isinstance(data.get("identify"), dict):
        data = {**data, "identify": {**data["identify"],
                                     "logs": [str(Path(p).resolve()) for p in identify_logs]}}
    try:
        return _recipe(path, data)
    except QuadsynError as exc:
        raise type(exc)(f"{path}: {exc}") from None


def _recipe(path: Path, data) -> Recipe:
    from .controllers import REGISTRY
    data = check_keys(data, "recipe", TOP_KEYS, required=("name",))
    name = data["name"]
    check_name(name, "name")                  # it names the run folder runs/<name>/
    if not any(data.get(k) is not None for k in ("simulate_log", "identify", "synthesize",
                                                   "validate")):
        raise RecipeError("recipe: has no simulate_log, identify, synthesize or validate section, "
                          "so there is nothing to run")
    vehicle = check_keys(data.get("vehicle") or {}, "vehicle", ("dx", "dy"))
    base = path.parent
    identify = _identify(data["identify"], base) if data.get("identify") is not None else None
    model = None
    if data.get("model") is not None:
        if not isinstance(data["model"], str) or not data["model"]:
            raise RecipeError(f"model should be a path to a model.yaml but is "
                              f"{short(data['model'])}")
        model = base / data["model"]
        check_file(model, "model", "a model.yaml")
    dx = check_float(vehicle.get("dx", 0.0), "vehicle.dx")
    dy = check_float(vehicle.get("dy", 0.0), "vehicle.dy")
    controllers = _controllers(data["synthesize"], dx, dy, base) \
        if data.get("synthesize") is not None else ()
    levels = {c.name: REGISTRY[c.type].level for c in controllers}
    validate = ValidateConfig.parse(data["validate"], "validate",
                                    ValidateContext(base, levels)) \
        if data.get("validate") is not None else None
    simulate_log = None
    if data.get("simulate_log") is not None:
        from .stages.simulate_log import SimulateLogConfig
        simulate_log = SimulateLogConfig.parse(data["simulate_log"], "simulate_log",
                                               ValidateContext(base, levels))
    return Recipe(path, name, dx, dy, identify, model, controllers, validate, dict(data),
                  simulate_log)
