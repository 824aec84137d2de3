"""The typed ``model.yaml`` (and ``first_order.yaml``): what identify writes, checked when read.

A model file is read back by synthesize (``--model``, the recipe's ``model:``) and by validate
(a ``model`` plant, ``disturbance: identified``, ``sensing: identified``). It is parsed by the
recipe's machinery (:mod:`quadsyn.spec`): unknown keys are refused with the closest name, the
velocity model itself by :meth:`VelocityModel.from_dict` (every parameter, delay and offset with
its key), and every number of the fit's blocks (standard errors, disturbance, sensing) must be
finite. ``format`` is :data:`FORMAT` (absent: 1, written before the key).

Format 2 adds the ``equations`` block (:func:`quadsyn.models.equations.equations_block`: the
equation, per axis its parameters and transfer function with its delay, the coupling terms by
axis), which identify writes from params, delay_s, point_of_interest and J2. It is optional on
read (files of format 1 have none; quadsyn models from params) and, when present, must be the
block those keys give (:func:`quadsyn.models.equations.check_equations`). An older quadsyn refuses
a format-2 file by its format, not by an unknown key.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ModelError, QuadsynError
from ..spec import (
    Spec,
    block,
    choice,
    finite_tree,
    format_version,
    number,
    option,
    optional,
    text,
)

FORMAT = 2


_format = format_version(FORMAT, "model files", "identify", ModelError)


def _stderr(v, k):
    """Standard errors by name: each a non-negative finite number, or null (not identified)."""
    from ..checks import check_float
    block()(v, k)
    for name, x in v.items():
        if x is not None:
            check_float(x, f"{k}.{name}", nonnegative=True, error=ModelError)
    return v


def _listed(v, k):
    if not isinstance(v, list):
        raise ModelError(f"{k} should be a list but is {type(v).__name__}")
    return finite_tree(v, k)


def _ranges(v, k):
    """``excitation``: per axis, ``command`` and ``velocity`` as [low, high], low <= high."""
    block()(v, k)
    for axis, r in v.items():
        block()(r, f"{k}.{axis}")
        for name, pair in r.items():
            where = f"{k}.{axis}.{name}"
            finite_tree(pair, where)
            numbers = isinstance(pair, list) and len(pair) == 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in pair)
            if not (numbers and pair[0] <= pair[1]):
                from ..checks import short
                raise ModelError(f"{where} should be [low, high] with low <= high but is "
                                 f"{short(pair)}")
    return v


@dataclass(frozen=True)
class ModelFile(Spec):
    """The keys of ``model.yaml``."""

    kind: str = option(choice("velocity"), "velocity", doc="the model's kind")
    structure: str = option(choice("diagonal", "full", "second_order"),
                            "diagonal", doc="the model structure identified")
    params: dict = option(block(), None, doc="p1..p18 of the velocity model (eq. 5)")
    delay_s: dict | None = option(optional(block()), None, doc="input delay per axis [s]")
    point_of_interest: dict | None = option(optional(block()), None,
                                            doc="dx, dy of the point controlled [m]")
    J2: dict | None = option(optional(block()), None, doc="second-order coefficients per axis")
    first_order_reduction: dict | None = option(optional(block()), None,
                                                doc="the stated first-order reduction")
    reduced_from: dict | None = option(optional(block()), None,
                                       doc="the second-order model this one reduces")
    stderr: dict | None = option(optional(_stderr), None, doc="standard errors of the params")
    stderr_delay_s: dict | None = option(optional(_stderr), None,
                                         doc="standard errors of the delays [s]")
    stderr_J2: dict | None = option(optional(_stderr), None, doc="standard errors of J2")
    filter_lambda: float | None = option(optional(number(positive=True)), None,
                                         doc="the regressor filter's pole [1/s]")
    estimator: str | None = option(optional(text()), None, doc="the estimator used")
    delay_search: dict | None = option(optional(block()), None, doc="how delays were searched")
    disturbance: dict | None = option(optional(block()), None,
                                      doc="the identified input disturbance")
    sensing: dict | None = option(optional(block()), None,
                                  doc="the identified position/velocity sensing errors")
    excitation: dict | None = option(optional(_ranges), None,
                                     doc="per axis, the range of the commands and velocities "
                                         "the model was identified on (0.5-99.5 %)")
    equations: dict | None = option(optional(block()), None,
                                    doc="the equations' structure: transfer function and delay "
                                        "per axis, coupling terms (format 2; checked against "
                                        "params)")
    sources: list | None = option(optional(_listed), None, doc="the logs and their sha256")
    format: int = option(_format, 1, doc="the model-file format (absent: 1)")


def check_model_doc(doc: Any, where: str) -> dict:
    """``doc`` (a model.yaml read from ``where``) checked key by key; returned as read."""
    from .velocity import VelocityModel
    if not isinstance(doc, dict):
        raise ModelError(f"{where}: should be a mapping with kind, params, delay_s but is "
                         f"{type(doc).__name__}")
    try:
        ModelFile.parse(doc, f"{where}:")
    except QuadsynError as exc:
        raise ModelError(str(exc)) from None
    model = VelocityModel.from_dict(doc, where)
    if doc.get("equations") is not None:
        from .equations import check_equations
        check_equations(doc["equations"], model, where)
    return doc


def read_model_file(path: Path) -> dict:
    """The model.yaml at ``path``, read by the hardened loader and checked."""
    from ..artifacts import read_yaml
    return check_model_doc(read_yaml(path, error=ModelError), str(path))
