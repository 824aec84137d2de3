"""The recipe: one YAML file describing one pipeline, loaded and checked in one place.

Unknown keys are errors everywhere. Each stage's section becomes a typed config here, so every
error a recipe alone can show is raised before any stage runs: controller entries are parsed
into their family's spec (:mod:`quadsyn.controllers`), the validate section into scenarios whose
plants, references and initial states are typed specs too (:mod:`quadsyn.scenario`), with the
cross-references between them and the files they name checked.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .checks import (
    check_choice,
    check_file,
    check_float,
    check_keys,
    check_name,
    closest_hint,
    short,
)
from .errors import QuadsynError, RecipeError
from .identify.fit import DELAY_MAX_S
from .logs.readers import FORMATS, ULOG_TOPICS
from .logs.rosbag import ROLES
from .logs.ulog_map import ULOG_FIELDS
from .models.velocity import AXES, MODEL_DELAY_MAX_S
from .safe_yaml import load_yaml
from .scenario import Scenario, ValidateConfig, ValidateContext  # noqa: F401  (re-exported)
from .simulate_log_spec import SimulateLogConfig
from .spec import Spec, choice, described, internal, name_map, number, option, optional, required

TOP_KEYS = ("name", "vehicle", "simulate_log", "identify", "model", "synthesize", "validate")
ULOG_MULTI_ID_MAX = 255          # a ULog multi_id is one byte
ESTIMATORS = ("least_squares", "instrumental")
STRUCTURES = ("diagonal", "full", "second_order")
LOG_MAPPINGS = ("columns", "variables", "topics", "instances", "fields")
MAPPING_FORMATS = {"columns": {"csv"}, "variables": {"mat"}, "topics": {"rosbag", "ulog"},
                   "instances": {"ulog"}, "fields": {"ulog"}}   # the formats each applies to
ENTRY_DEFAULTS = ("format", *LOG_MAPPINGS, "time")   # identify keys that are each log's default


def _hint(name, allowed) -> str:
    hint = closest_hint(name, allowed)
    return f" ({hint})" if hint else ""


@described("mapping", "rosbag: role (commands, odometry, pose, velocity, desired) -> topic or "
                      "{topic, frame}; ulog: topic quadsyn reads -> the log's topic")
def _topic_map(value, key: str) -> dict:
    """role -> topic name, or -> {topic, frame} (ROS bags, checked further by the bag reader);
    a ULog topic quadsyn reads -> the log's topic name. Each key is one or the other (the sets
    are disjoint: one mapping can serve bags and ULogs)."""
    ok = isinstance(value, dict) and all(
        isinstance(k, str) and (isinstance(v, str) or (isinstance(v, dict) and all(
            isinstance(x, str) for x in v.values()))) for k, v in value.items())
    if not ok:
        raise RecipeError(f"{key} should map roles (commands, odometry, pose, velocity, desired) "
                          "to topic names or {topic, frame} mappings, or ULog topics to the "
                          "log's topic names")
    for k, v in value.items():
        if k not in ROLES and k not in ULOG_FIELDS:
            raise RecipeError(f"{key}: unknown key {short(k)} (ROS bag roles: "
                              f"{', '.join(ROLES)}; ULog topics: {', '.join(ULOG_FIELDS)})"
                              f"{_hint(k, (*ROLES, *ULOG_FIELDS))}")
        if k in ULOG_FIELDS and not isinstance(v, str):
            raise RecipeError(f"{key}.{k} should be the log's topic name but is {short(v)}")
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in value.items()}


@described("mapping", "ULog topic quadsyn reads -> {field quadsyn reads -> the log's field}")
def _field_map(value, key: str) -> dict:
    """ULog topic -> {field -> the log's field name} (see :mod:`quadsyn.logs.ulog_map`)."""
    if not isinstance(value, dict):
        raise RecipeError(f"{key} should map ULog topics to {{field: the log's field}} mappings "
                          f"but is {short(value)}")
    out = {}
    for name, mapping in value.items():
        if name not in ULOG_FIELDS:
            raise RecipeError(f"{key}: unknown topic {short(name)} (quadsyn reads "
                              f"{', '.join(ULOG_FIELDS)}){_hint(name, ULOG_FIELDS)}")
        if not isinstance(mapping, dict) or not mapping:
            raise RecipeError(f"{key}.{name} should map field names to the log's field names "
                              f"but is {short(mapping)}")
        for field_name, target in mapping.items():
            if field_name not in ULOG_FIELDS[name]:
                raise RecipeError(f"{key}.{name}: unknown field {short(field_name)} (quadsyn "
                                  f"reads {', '.join(ULOG_FIELDS[name])})"
                                  f"{_hint(field_name, ULOG_FIELDS[name])}")
            if not isinstance(target, str) or not target:
                raise RecipeError(f"{key}.{name}.{field_name} should be the log's field name "
                                  f"but is {short(target)}")
        out[name] = dict(mapping)
    return out


@described("mapping", f"ULog topic -> multi_id 0..{ULOG_MULTI_ID_MAX}")
def _instance_map(value, key: str) -> dict:
    """ULog topic name -> the multi_id of the instance to read (an integer 0..255)."""
    if not isinstance(value, dict):
        raise RecipeError(f"{key} should map ULog topic names to instance numbers (multi_id), "
                          f"e.g. {{vehicle_local_position: 0}}, but is {short(value)}")
    out = {}
    for name, want in value.items():
        if name not in ULOG_TOPICS:
            raise RecipeError(f"{key}: unknown topic {short(name)} (quadsyn reads "
                              f"{', '.join(ULOG_TOPICS)})")
        if isinstance(want, bool) or not isinstance(want, int) or \
                not 0 <= want <= ULOG_MULTI_ID_MAX:
            raise RecipeError(f"{key}.{name} should be an instance number (multi_id, an integer "
                              f"0..{ULOG_MULTI_ID_MAX}) but is {short(want)}")
        out[name] = want
    return out


@described("path", "a file, or a ROS 2 bag folder")
def _log_path(value, key: str) -> str:
    if not isinstance(value, str) or not value:
        raise RecipeError(f"{key} should be a file path but is {short(value)}")
    return value


@dataclass(frozen=True)
class LogEntry(Spec):
    """One log of identify.logs / validation_logs with its own layout (recipe keys as defaults).
    """

    path: Path = required(_log_path, doc="the flight log, relative to the recipe's folder")
    format: str = option(choice(*FORMATS), "auto",
                         doc="the log's format (auto: from the file name)")
    columns: dict = option(optional(name_map(), {}), {},
                           doc="csv: canonical name -> column in the file")
    variables: dict = option(optional(name_map(), {}), {},
                             doc="mat: canonical name -> 'var' or 'var[row]'")
    topics: dict = option(optional(_topic_map, {}), {},
                          doc="rosbag: role -> topic; ulog: topic quadsyn reads -> the log's")
    time: str = option(choice("measured", "nominal"), "measured",
                       doc="measured: the logged timestamps; nominal: a fixed dt")
    key: str = internal("identify.logs")
    explicit: tuple[str, ...] = internal(())         # which mappings the entry itself gave
    instances: dict = option(optional(_instance_map, {}), {},
                             doc="ulog: topic name -> multi_id of the instance to read")
    given: tuple[str, ...] = internal(())            # every key the entry itself gave
    fields: dict = option(optional(_field_map, {}), {},
                          doc="ulog: topic -> {field quadsyn reads -> the log's field}")


@described("list", "file paths or log mappings (see identify.logs[i])", spec=LogEntry)
def _log_list(value, key: str) -> tuple[LogEntry, ...]:
    """Each entry a path or a mapping {path, format, columns | variables | topics |
    topics, fields, instances, time}; paths are resolved and checked by
    :meth:`IdentifyConfig.check`."""
    if isinstance(value, (str, dict)):
        value = [value]
    if not isinstance(value, list):
        raise RecipeError(f"{key} should be a list of file paths or log mappings but is "
                          f"{short(value)}")
    out = []
    for i, v in enumerate(value):
        k = f"{key}[{i}]"
        v = {"path": v} if isinstance(v, str) else v
        entry = LogEntry.parse(v, k)
        explicit = tuple(m for m in LOG_MAPPINGS if m in v)
        if explicit and not set.intersection(*(MAPPING_FORMATS[m] for m in explicit)):
            raise RecipeError(f"{k}: give the mappings of one format: columns (csv), variables "
                              "(mat), topics (rosbag), or topics, fields and instances (ulog); "
                              f"not {' and '.join(explicit)}")
        out.append(entry.replace(key=k, explicit=explicit, given=tuple(v)))
    return tuple(out)


@described("'auto', 'none' or mapping", "u_l, u_m, u_n, omega -> delay >= 0")
def _delay(value, key: str):
    if isinstance(value, dict):
        delay = check_keys(value, key, AXES, required=AXES)
        return {a: check_float(delay[a], f"{key}.{a}", nonnegative=True) for a in AXES}
    return check_choice(value, key, ("auto", "none"))


@described("float", ">= 0.05, < 0.9")
def _holdout(value, key: str) -> float:
    holdout = check_float(value, key, minimum=0.05,
                          why="a held-out tail needs samples to validate on")
    if holdout >= 0.9:
        raise RecipeError(f"{key} should be a fraction below 0.9 but is {holdout:g}")
    return holdout


@dataclass(frozen=True)
class IdentifyConfig(Spec):
    """The ``identify`` section: which logs, how they are read, and how the model is fitted."""

    logs: tuple[Path, ...] = required(_log_list, doc="training logs, one or more")
    validation_logs: tuple[Path, ...] = option(
        _log_list, (), doc="held-out logs; without them the last holdout fraction is held out")
    holdout: float = option(_holdout, 0.25,
                            doc="fraction of each log held out when no validation_logs are given")
    format: str = option(choice(*FORMATS), "auto", doc="every log's default format")
    columns: dict = option(optional(name_map(), {}), {},
                           doc="csv: canonical name -> column name in the file")
    time: str = option(choice("measured", "nominal"), "measured",
                       doc="measured: the logged timestamps; nominal: a fixed dt")
    structure: str = option(choice(*STRUCTURES), "diagonal",
                            doc="diagonal (8 parameters), full (18) or second_order")
    filter_lambda: float = option(
        number(positive=True, maximum=100.0,
               why="rad/s: the filter must stay well below a log's sampling rate"),
        1.0, doc="pole of the lambda/(s+lambda) regressor filter", unit="rad/s")
    delay: str | dict = option(_delay, "auto",
                               doc="input delay per axis: searched (auto), none, or given",
                               unit="s")
    refine: str = option(choice("output_error", "none"), "output_error",
                         doc="output-error refinement of the least-squares fit")
    log_entries: tuple[LogEntry, ...] = internal(())
    validation_entries: tuple[LogEntry, ...] = internal(())
    variables: dict = option(optional(name_map(), {}), {},
                             doc="mat: canonical name -> 'var' or 'var[row]'")
    delay_max_s: float | None = option(
        optional(number(positive=True, maximum=MODEL_DELAY_MAX_S,
                        why="s; the delay search grid and the predictor's history grow with "
                            "it")),
        None, doc="upper bound of the delay search (null: adaptive)", unit="s")
    disturbance: str = option(choice("gauss_markov", "spectral", "none"), "gauss_markov",
                              doc="the disturbance model fitted to the residuals")
    topics: dict = option(optional(_topic_map, {}), {},
                          doc="rosbag: role -> topic; ulog: topic quadsyn reads -> the log's")
    estimator: str = option(choice(*ESTIMATORS), "least_squares",
                            doc="least_squares, or instrumental (the desired trajectory as "
                                "instrument)")
    instances: dict = option(optional(_instance_map, {}), {},
                             doc="ulog: topic name -> multi_id of the instance to read")
    fields: dict = option(optional(_field_map, {}), {},
                          doc="ulog: topic -> {field quadsyn reads -> the log's field}")

    def check(self, key, ctx):
        if self.estimator == "instrumental" and self.structure != "diagonal":
            raise RecipeError(f"{key}.estimator: instrumental is implemented for structure "
                              f"diagonal, not {self.structure}")
        if isinstance(self.delay, dict):
            limit = self.delay_max_s or DELAY_MAX_S
            for a, v in self.delay.items():
                check_float(v, f"{key}.delay.{a}", maximum=limit, why=f"{key}.delay_max_s")
        base = getattr(ctx, "base_dir", None)
        entries = self._resolved(self.logs, base)
        ventries = self._resolved(self.validation_logs, base)
        _distinct_logs((*entries, *ventries))
        return self.replace(logs=tuple(e.path for e in entries),
                            validation_logs=tuple(e.path for e in ventries),
                            log_entries=entries, validation_entries=ventries)

    def _resolved(self, entries: tuple[LogEntry, ...], base: Path | None) -> tuple[LogEntry, ...]:
        """Each entry with the section's layout keys as defaults and its path resolved and
        checked (ROS 2 bags are folders)."""
        out = []
        for e in entries:
            defaults = {k: getattr(self, k) for k in ENTRY_DEFAULTS if k not in e.given}
            path = Path(e.path)
            path = path if path.is_absolute() or base is None else Path(base) / path
            check_file(path, f"{e.key}.path", "a flight log", folder_ok=True)
            out.append(e.replace(path=path, **defaults))
        return tuple(out)


def _distinct_logs(entries: tuple[LogEntry, ...]) -> None:
    """Each log file once (by the file itself: a second spelling, a symlink or a hard link is
    the same log): a training log given twice is fitted twice, and a validation log the fit saw
    is not held out."""
    seen: dict[tuple[int, int], LogEntry] = {}
    for e in entries:
        try:
            st = os.stat(e.path)
        except OSError:
            continue                    # check_file has said what is wrong with it
        first = seen.setdefault((st.st_dev, st.st_ino), e)
        if first is not e:
            why = ("a validation log must be one the fit does not see"
                   if "validation" in e.key and "validation" not in first.key
                   else "a log given twice is fitted twice")
            raise RecipeError(f"{e.key}: {e.path} is the log of {first.key} again "
                              f"({why})")


@dataclass(frozen=True)
class VehicleSpec(Spec):
    """The ``vehicle`` section: the point of interest's offset from the centre of mass."""

    dx: float = option(number(), 0.0, doc="offset of the point of interest along x_body",
                       unit="m")
    dy: float = option(number(), 0.0, doc="offset of the point of interest along y_body",
                       unit="m")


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
    simulate_log: SimulateLogConfig | None = None   # the simulate_log section

    @property
    def base_dir(self) -> Path:
        return self.path.parent

    def controller(self, name: str) -> ControllerEntry:
        for c in self.controllers:
            if c.name == name:
                return c
        raise RecipeError(f"{self.path}: no controller named '{name}'")


MAX_CONTROLLERS = 100   # synthesize.controllers: a fast NMPC compiles C for seconds to a minute


def _controllers(d, dx: float, dy: float, base: Path | None = None
                 ) -> tuple[ControllerEntry, ...]:
    from .controllers import REGISTRY, LoadContext  # registers every family
    d = check_keys(d, "synthesize", ("controllers",), required=("controllers",))
    entries = d["controllers"]
    if not isinstance(entries, list) or not entries:
        raise RecipeError("synthesize.controllers should be a non-empty list")
    if len(entries) > MAX_CONTROLLERS:
        raise RecipeError(f"synthesize.controllers has {len(entries):,} entries, more than the "
                          f"{MAX_CONTROLLERS} quadsyn synthesizes from one recipe (each may "
                          "compile a solver); split the recipe")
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
        same = [j for j, e in enumerate(earlier) if e.casefold() == name.casefold()]
        if same:
            other = list(earlier)[same[0]]
            case = "" if other == name else (f" as '{other}'; names that differ only in case "
                                             "are one file on macOS and Windows")
            raise RecipeError(f"{key}.name: controller name '{name}' is used twice (also "
                              f"synthesize.controllers[{same[0]}]{case})")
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


IDENTIFIED_BLOCKS = {"disturbance": ("gauss_markov", "spectral"), "sensing": ("spectral",)}


def check_identified_blocks(validate, identify, model: Path | None) -> None:
    """A plant option ``disturbance: identified`` (or ``sensing: identified``) needs that block
    in the model.yaml the plant is built on: checked at load time where the recipe decides it
    (the plant's own ``path``, the recipe's ``model``, or the identify section it will run);
    only a model found through the synthesized controllers is left to validate."""
    from .models.model_file import read_model_file
    for scenario in validate.scenarios:
        plant = scenario.plant
        for name, how in IDENTIFIED_BLOCKS.items():
            if getattr(plant, name, "none") != "identified":
                continue
            key = f"{scenario.key}.plant.{name}"
            source = getattr(plant, "resolved", None) or model
            if source is not None:
                if not read_model_file(source).get(name):
                    raise RecipeError(f"{key}: identified, but {source} has no {name} block "
                                      f"(identify with disturbance: {' or '.join(how)})")
            elif identify is not None and identify.disturbance not in how:
                raise RecipeError(f"{key}: identified, but identify.disturbance is "
                                  f"{short(identify.disturbance)}: the model it writes has no "
                                  f"{name} block (set it to {' or '.join(how)})")


def _recipe(path: Path, data) -> Recipe:
    from .controllers import REGISTRY
    data = check_keys(data, "recipe", TOP_KEYS, required=("name",))
    name = data["name"]
    check_name(name, "name")                  # it names the run folder runs/<name>/
    if not any(data.get(k) is not None for k in ("simulate_log", "identify", "synthesize",
                                                   "validate")):
        raise RecipeError("recipe: has no simulate_log, identify, synthesize or validate section, "
                          "so there is nothing to run")
    vehicle = VehicleSpec.parse(data.get("vehicle") or {}, "vehicle")
    base = path.parent
    identify = IdentifyConfig.parse(data["identify"], "identify", ValidateContext(base, {})) \
        if data.get("identify") is not None else None
    model = None
    if data.get("model") is not None:
        if not isinstance(data["model"], str) or not data["model"]:
            raise RecipeError(f"model should be a path to a model.yaml but is "
                              f"{short(data['model'])}")
        model = base / data["model"]
        check_file(model, "model", "a model.yaml")
    dx, dy = vehicle.dx, vehicle.dy
    controllers = _controllers(data["synthesize"], dx, dy, base) \
        if data.get("synthesize") is not None else ()
    levels = {c.name: REGISTRY[c.type].level for c in controllers}
    validate = ValidateConfig.parse(data["validate"], "validate",
                                    ValidateContext(base, levels)) \
        if data.get("validate") is not None else None
    if validate is not None:
        check_identified_blocks(validate, identify, model)
    simulate_log = None
    if data.get("simulate_log") is not None:
        simulate_log = SimulateLogConfig.parse(data["simulate_log"], "simulate_log",
                                               ValidateContext(base, levels))
    return Recipe(path, name, dx, dy, identify, model, controllers, validate, dict(data),
                  simulate_log)
