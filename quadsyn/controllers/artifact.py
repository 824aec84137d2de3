"""The typed controller artifact: what a family's YAML holds, checked when it is read back.

A synthesized controller is written as ``<name>.yaml``; validate and export read it back, and a
file edited by hand (or by another version of quadsyn) is input like any other. Each family
declares its artifact as a :class:`ArtifactSpec` subclass, parsed by the recipe's machinery
(:mod:`quadsyn.spec`): unknown keys are refused with the closest name, missing ones named, every
value checked with its key path (``kin.yaml: K1 should be positive ...``), so a tampered file is
exit 2 naming the file and key, never an error inside a solver.

Every artifact carries ``format`` (:data:`FORMAT`); a file without it is of format 1 (written
before the key), one of a newer format is refused.

Every artifact is sealed (:data:`SEAL`): the sha256 of all it holds, taken when it was
synthesized. A certificate is computed on the artifact's values; the families whose certificate
is cheap recompute it when the file is read (their ``recertify`` hook), and for every family the
seal says whether the values are still the ones it was computed on. A file edited by hand, even
consistently (a gain and its margin), is refused: its certificate is never shown as passed.
The seal is not a signature (whoever edits a file on purpose can recompute it); it catches the
edits people make, not forgery.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import RecipeError
from ..spec import (
    Spec,
    block,
    choice,
    format_version,
    identifier,
    names,
    nested,
    number,
    option,
    optional,
    required,
    text,
    vector,
)
from .period import PERIOD_RANGE_S, PERIOD_WHY

FORMAT = 1                              # the controller-artifact format this version writes
SEAL = "content_sha256"                 # the key of the seal (:func:`content_digest`)
LEVELS = ("velocity", "thrust_attitude", "motor")


def period_check(v, k):
    """A control period [s] in :data:`PERIOD_RANGE_S`."""
    lo, hi = PERIOD_RANGE_S
    return number(positive=True, minimum=lo, maximum=hi, why=PERIOD_WHY)(v, k)


_format = format_version(FORMAT, "controller artifacts", "synthesize")


def velocity_model(v, k):
    """The identified model a velocity-level controller carries (``model.yaml``'s mapping)."""
    from ..errors import ModelError
    from ..models.velocity import VelocityModel
    try:
        VelocityModel.from_dict(v, k)
    except ModelError as exc:
        raise RecipeError(str(exc)) from None
    return v


def gains(n: int = 4):
    """A positive diagonal gain as written (a list of ``n``)."""
    check = vector(n, positive=True)
    return lambda v, k: (check(v, k), v)[1]


def kept(check):
    """``check`` the value but keep it as written (artifacts are passed on as read)."""
    return lambda v, k: (check(v, k), v)[1]


MODEL_FILE_MAX_BYTES = 16 << 20        # a model.yaml is a few kB; a bigger file is not one
MODEL_SUFFIXES = (".yaml", ".yml")


def _sha256_hex(v, k):
    if not (isinstance(v, str) and len(v) == 64 and all(c in "0123456789abcdef" for c in v)):
        from ..checks import short
        raise RecipeError(f"{k} should be a sha256 (64 hex digits) but is {short(v)}")
    return v


def _model_path(v, k):
    text()(v, k)
    if not v or not v.lower().endswith(MODEL_SUFFIXES):
        from ..checks import short
        raise RecipeError(f"{k} should name the model .yaml the controller was synthesized "
                          f"on but is {short(v)}")
    return v


@dataclass(frozen=True)
class ModelSource(Spec):
    """``model_source``: the model file a velocity controller was synthesized on."""

    path: str = required(_model_path, doc="the model .yaml, relative to the artifact's folder")
    sha256: str = required(_sha256_hex, doc="its sha256 when the controller was synthesized")


@dataclass(frozen=True)
class RecipeEntry(Spec):
    """``recipe_entry``: which recipe entry a controller was synthesized from."""

    sha256: str = required(_sha256_hex, doc="digest of its synthesize.controllers entry as parsed "
                           "(every key, defaults included) and of the entries it used "
                           "(quadsyn.stages.synthesize.entry_digests)")
    uses: tuple = option(names(), (), doc="the earlier controllers its synthesis read")


@dataclass(frozen=True, kw_only=True)
class ArtifactSpec(Spec):
    """The keys every controller artifact has. A family's subclass adds its own."""

    name: str = required(identifier(), doc="the controller's name (its file is <name>.yaml)")
    type: str = required(text(), doc="the family (checked against the registry)")
    level: str = required(choice(*LEVELS), doc="what it commands")
    format: int = option(_format, 1, doc="the artifact format (absent: 1)")
    certificate: dict = required(block(), doc="the synthesis checks and what they guarantee")
    model_source: dict | None = option(optional(kept(nested(ModelSource))), None,
                                       doc="the model file it was synthesized on and its sha256")
    recipe_entry: dict | None = option(optional(kept(nested(RecipeEntry))), None,
                                       doc="the recipe entry it was synthesized from (validate "
                                           "refuses it for a recipe whose entry differs)")
    content_sha256: str | None = option(optional(_sha256_hex), None,
                                        doc="the seal: sha256 of everything else in the file "
                                            "when it was synthesized (content_digest); a file "
                                            "whose content no longer gives it is refused")


def content_digest(doc: dict) -> str:
    """The seal of artifact ``doc``: :func:`quadsyn.spec.digest` of all it holds but the seal
    itself and ``model_source.path`` (written relative to the artifact's folder and resolved when
    read; the model's content is sealed by ``model_source.sha256``)."""
    from ..spec import digest
    body = {k: v for k, v in doc.items() if k != SEAL}
    if isinstance(body.get("model_source"), dict):
        body["model_source"] = {k: v for k, v in body["model_source"].items() if k != "path"}
    return digest(body)


def seal(doc: dict) -> dict:
    """``doc`` with its seal (:data:`SEAL`) set to :func:`content_digest`; synthesize seals
    every artifact it writes, after every other key is set."""
    doc[SEAL] = content_digest(doc)
    return doc


def check_seal(doc: dict, where: str) -> None:
    """Refuse an artifact whose content is not what it was synthesized with (its seal differs
    or is missing). Called after every other check, so that an edit another check names more
    precisely (a key's range, a certificate margin, the model file) is said that way."""
    if doc.get(SEAL) is None:
        raise RecipeError(f"{where}: has no {SEAL} (the seal synthesize writes; this file was "
                          "written by an older quadsyn or edited): synthesize again")
    found = content_digest(doc)
    if found != doc[SEAL]:
        raise RecipeError(f"{where}: its content is not what it was synthesized with ({SEAL} "
                          f"{doc[SEAL][:12]}..., the content's {found[:12]}...): edited after "
                          "synthesis, so its certificate cannot be trusted; synthesize again")


def artifact_family(doc: Any, where: str):
    """The family of the artifact ``doc`` read from ``where`` (by its ``type``)."""
    from ..checks import not_one_of
    from .base import REGISTRY
    if not isinstance(doc, dict):
        raise RecipeError(f"{where}: should be a mapping (a synthesized controller) but is "
                          f"{type(doc).__name__}")
    if "type" not in doc:
        raise RecipeError(f"{where}: missing required key 'type'")
    kind = doc["type"]
    if not isinstance(kind, str) or kind not in REGISTRY:
        raise not_one_of(f"{where}: type", kind, sorted(REGISTRY))
    return REGISTRY[kind]


def parse_artifact(family, doc: Any, where: str) -> ArtifactSpec:
    """``doc`` (a controller YAML read back from ``where``) parsed by its family's artifact
    spec, and its control period checked: errors name ``where`` and the key."""
    spec = family.artifact.parse(doc, f"{where}:")
    if spec.level != family.level:
        raise RecipeError(f"{where}: level is {spec.level!r} but a {family.type} controller "
                          f"commands {family.level!r}")
    period_check(family.period(doc), f"{where}: control period")
    verify_certificate(family, doc, where)
    return spec


def verify_certificate(family, doc: dict, where: str) -> None:
    """Refuse a certificate its own artifact does not bear out: a check whose ``passed``
    disagrees with its margin, a ``passed`` its gating checks do not give, or (families with a
    ``recertify`` hook) a margin the artifact's own values do not give."""
    from ..certificates import disagreements
    from ..errors import QuadsynError
    try:
        recomputed = family.recertify(doc) if family.recertify is not None else None
    except QuadsynError as exc:
        raise RecipeError(f"{where}: {exc}") from None
    problems = disagreements(doc["certificate"], recomputed)
    if problems:
        raise RecipeError(f"{where}: {problems[0]}: the certificate does not hold for this file "
                          "(edited after synthesis?); synthesize again")


def build_controller(name: str, art: dict, where: str | None = None, checked: bool = False):
    """The ready controller of artifact ``art`` (the file ``where``, default ``<name>.yaml``).

    The artifact is parsed by its family's artifact spec first (``checked``: it came from
    :func:`read_controller`, which did it): a file edited by hand (a missing or unknown key, a
    value of the wrong kind, shape or range, a NaN) is refused with one line naming the file
    and the key."""
    from ..errors import QuadsynError
    where = where or f"{name}.yaml"
    family = artifact_family(art, where)
    if not checked:
        parse_artifact(family, art, where)
        check_seal(art, where)
    try:
        return family.build(art)
    except QuadsynError as exc:          # e.g. a model with a negative delay
        raise RecipeError(f"{where}: {exc}") from None


def read_controller(path, error=RecipeError) -> dict:
    """A synthesized controller YAML, checked by its family's artifact spec (exit 2 naming the
    file and key), its ``model_source.path`` resolved against the folder it was read from
    (written relative to it; absolute in artifacts of older versions) and checked
    (:func:`check_model_source`)."""
    from pathlib import Path

    from ..artifacts import read_yaml, resolve_artifact_path
    doc = read_yaml(path, error=error)
    try:
        parse_artifact(artifact_family(doc, str(path)), doc, str(path))
        src = doc.get("model_source")
        if isinstance(src, dict):
            doc["model_source"] = {**src, "path": str(resolve_artifact_path(src["path"],
                                                                             Path(path).parent))}
            check_model_source(doc, str(path))
        check_seal(doc, str(path))
    except RecipeError as exc:
        raise error(str(exc)) from None
    return doc


def check_model_source(doc: dict, where: str) -> None:
    """The model file ``model_source`` names (path resolved) is the one the controller was
    synthesized on: a file that is there must be a regular YAML file of model size whose sha256
    is the recorded one and whose velocity model is the embedded ``model`` (a file that has
    gone is allowed: the embedded model is used). Nothing else is read: a path that does not
    name a ``.yaml`` was refused by :class:`ModelSource` before any file was opened."""
    from pathlib import Path

    from ..artifacts import sha256
    from ..errors import QuadsynError
    src = doc["model_source"]
    p = Path(src["path"])
    try:
        if not p.exists():
            return
        if not p.is_file() or p.stat().st_size > MODEL_FILE_MAX_BYTES:
            raise RecipeError(f"{where}: model_source.path {p} is not a model file (a regular "
                              "YAML file of a few kB); synthesize again")
        digest = sha256(p)
    except OSError as exc:
        raise RecipeError(f"{where}: model_source.path {p} cannot be read ({exc.strerror})"
                          ) from None
    if digest != src["sha256"]:
        raise RecipeError(f"{where}: was synthesized on a model file of another content than "
                          f"{p} has now (model_source.sha256 {src['sha256'][:12]}..., the file's "
                          f"{digest[:12]}...): synthesize again on it, or restore it")
    if isinstance(doc.get("model"), dict):
        from ..models.model_file import read_model_file
        from ..models.velocity import VelocityModel
        try:
            named = VelocityModel.from_dict(read_model_file(p), str(p))
            embedded = VelocityModel.from_dict(doc["model"], f"{where}: model")
        except QuadsynError as exc:
            raise RecipeError(str(exc)) from None
        same = (np.allclose(named.params, embedded.params, rtol=1e-12, atol=0.0)
                and np.allclose(named.first_order().delay_s, embedded.delay_s, rtol=1e-12,
                                atol=0.0)
                and (named.dx, named.dy) == (embedded.dx, embedded.dy))
        if not same:
            raise RecipeError(f"{where}: model is not the model of {p} it names in "
                              "model_source (edited after synthesis?); synthesize again")
