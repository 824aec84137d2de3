"""The simulation plants a scenario can fly, and their initial states: one registry.

``PLANTS`` maps a recipe's ``plant`` type to a :class:`PlantKind`: the spec of the plant's
options, the controller level it accepts, and the spec of a scenario's ``initial`` state for it.
Both specs are parsed when the recipe is loaded; ``plant_spec.make(source)`` builds the plant
at validate time and ``initial_spec.state(plant)`` gives its state vector. A new plant is one
spec class (with ``make``), one initial-state class (with ``state``) and one registry line.

Plants: ``model`` (the identified velocity model of :mod:`quadsyn.models.velocity`),
``translational`` (:mod:`quadsyn.models.translational`), ``rigid_body``
(:mod:`quadsyn.models.rigid_body`, optionally with a constant motor bias).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ..checks import check_file, check_vector
from ..errors import RecipeError
from ..models import rigid_body as rb
from ..models import translational as tm
from ..models import velocity_loop as vl
from ..models.velocity import C_INDEX, M_INDEX
from ..spec import (
    Spec,
    choice,
    described,
    internal,
    nested,
    number,
    option,
    optional,
    parse_typed,
    required,
    text,
    vector,
)
from .perturbations import PlantOptions


@dataclass(frozen=True)
class PlantSource:
    """The inputs a plant is built from besides its spec, resolved by the stage that flies it
    (the plant never reads controller artifacts): the design velocity model and its model.yaml.

    ``model`` is the velocity model's mapping (model.yaml's kind/params/delay_s), ``name`` where
    it came from (for messages), ``model_yaml`` the whole model.yaml when there is one (its
    ``disturbance``, ``sensing`` and standard errors), ``missing`` the one-line reason a needed
    model.yaml is absent (raised only by a plant option that needs it).
    """

    key: str = "plant"
    model: Mapping | None = None
    name: str = ""
    model_yaml: Mapping | None = None
    missing: str | None = None

    @classmethod
    def from_file(cls, key: str, path: Path | None) -> PlantSource:
        """The model.yaml at ``path`` (None: no design model)."""
        if path is None:
            return cls(key)
        from ..models.model_file import read_model_file
        doc = read_model_file(path)
        return cls(key, doc, str(path), doc)


def _within(v: np.ndarray, key: str, limit: float) -> np.ndarray:
    if np.any(np.abs(v) > limit):
        raise RecipeError(f"{key} = {v.tolist()} is beyond a flight's range (|value| at most "
                          f"{limit:g})")
    return v


# -- the identified velocity model ------------------------------------------------------------
@dataclass(frozen=True)
class VelocityInitial(Spec):
    """``initial: {eta: [x, y, z, psi], mu: [u_l, u_m, u_n, omega]}`` (mu defaults to 0)."""

    eta: np.ndarray = required(described("vector of 4", "each within 1e4")(
                               lambda v, k: _within(check_vector(v, k, 4), k, 1e4)),
                               doc="initial pose (x, y, z, psi)", unit="m, rad")
    mu: np.ndarray = option(vector(4), np.zeros(4),
                            doc="initial body velocity (u_l, u_m, u_n, omega)", unit="m/s, rad/s")

    def state(self, plant=None) -> np.ndarray:
        """The state vector; a second-order model (``plant.j2``) starts without acceleration;
        a high-fidelity plant (``state_from``) builds its own from the pose and velocity."""
        if hasattr(plant, "state_from"):
            return plant.state_from(self.eta, self.mu)
        x = np.concatenate([self.eta, self.mu])
        if getattr(plant, "j2", None) is not None:
            return np.concatenate([x, np.zeros(4)])
        return x


@dataclass(frozen=True)
class ModelPlantSpec(PlantOptions):
    """``plant: model`` or ``{type: model, path: model.yaml, <options>}`` (relative to the
    recipe): any identified model, also of another structure or other logs than the
    controllers' (model mismatch). Mismatch factors: ``mass`` on the linear axes' M entries,
    ``inertia`` on the yaw one, ``drag`` on the C entries, ``delay`` on the delays."""

    kind: ClassVar = "model"
    path: str | None = option(text(), None, doc="a model.yaml to fly instead of the recipe's model")
    resolved: Path | None = internal()

    def check(self, key, ctx):
        self.check_options(key, takes_wind=False, velocity_view=True, stderr=True)
        if self.path is None:
            return None
        path = Path(self.path)
        base = getattr(ctx, "base_dir", None)
        if base is not None and not path.is_absolute():
            path = Path(base) / path
        check_file(path, f"{key}.path", "a model.yaml")
        return self.replace(resolved=path)

    def model_doc(self, source: PlantSource) -> tuple[dict, str, dict | None]:
        """(model dict, its name, the full model.yaml when there is one) of this plant: the
        scenario's own ``path``, else the design model the stage resolved."""
        src = source
        if self.resolved is not None and source.name != str(self.resolved):
            src = PlantSource.from_file(source.key, self.resolved)   # not read by the stage
        if src.model is None:
            raise RecipeError(f"{source.key}: plant 'model' needs a velocity model (the "
                              "scenario's path, the recipe's model key, or a velocity "
                              "controller built on one)")
        needs_full = getattr(self, "disturbance", "none") == "identified" or (
            self.mismatch is not None and self.mismatch.from_stderr)
        if needs_full and src.model_yaml is None and src.missing:
            raise RecipeError(src.missing)
        return dict(src.model), src.name, src.model_yaml

    def disturbance_block(self, source: PlantSource, name: str = "disturbance") -> dict | None:
        """The model.yaml block ``name`` (``disturbance`` or ``sensing``) of this plant."""
        full = self.model_doc(source)[2]
        return None if full is None else full.get(name)

    def make(self, source: PlantSource, factors: dict | None = None,
             rng: np.random.Generator | None = None):
        """The model named here, else the recipe's, else the one the scenario's controllers
        were synthesized for (never a stale identify folder found by its default path); with
        the draw's mismatch ``factors`` (or its stderr draw from ``rng``) applied."""
        from ..models.velocity import VelocityModel
        doc, name, full = self.model_doc(source)
        model = VelocityModel.from_dict(doc, name)
        if self.mismatch is not None and self.mismatch.from_stderr:
            model = stderr_draw(model, full or doc, self.mismatch.scale, rng, source.key)
        elif factors:
            model = scaled_model(model, factors)
        model.check_invertible(name)
        return model


# -- the translational (thrust/attitude) model ------------------------------------------------
@dataclass(frozen=True)
class TranslationalInitial(Spec):
    """``initial: {position: [x, y, z], velocity: [vx, vy, vz]}`` (velocity defaults to 0)."""

    position: np.ndarray = required(vector(3), doc="initial position", unit="m")
    velocity: np.ndarray = option(vector(3), np.zeros(3), doc="initial velocity", unit="m/s")

    def state(self, plant=None) -> np.ndarray:
        if hasattr(plant, "state_from"):
            return plant.state_from(self.position, self.velocity)
        return np.concatenate([self.position, self.velocity])


@dataclass(frozen=True)
class TranslationalPlantSpec(PlantOptions):
    """``plant: {type: translational, psi, T_limit, eps_c_deg, g}``."""

    kind: ClassVar = "translational"
    psi: float = option(number(), 0.0, doc="the known yaw", unit="rad")
    T_limit: float = option(number(positive=True), 2 * tm.G,
                            doc="normalised thrust limit", unit="m/s^2")
    eps_c_deg: float = option(number(positive=True), 10.0,
                              doc="tilt limit of the thrust direction", unit="deg")
    g: float = option(number(positive=True), tm.G, doc="gravity", unit="m/s^2")

    def check(self, key, ctx):
        self.check_options(key, takes_wind=False, velocity_view=False, factors=())

    def make(self, source: PlantSource, factors: dict | None = None,
             rng=None) -> tm.TranslationalPlant:
        return tm.TranslationalPlant(self.psi, self.T_limit, self.eps_c_deg, self.g)


# -- the rigid-body (motor) model ---------------------------------------------------------------
@dataclass(frozen=True)
class RigidBodyInitial(Spec):
    """``initial: {position, yaw | yaw_deg, velocity, attitude: [roll, pitch], rates}`` (radians;
    missing entries are zero)."""

    position: np.ndarray = option(vector(3), np.zeros(3), doc="initial position", unit="m")
    yaw: float | None = option(number(), None, doc="initial yaw (or yaw_deg)", unit="rad")
    yaw_deg: float | None = option(number(), None, doc="initial yaw (or yaw)", unit="deg")
    velocity: np.ndarray = option(vector(3), np.zeros(3), doc="initial velocity", unit="m/s")
    attitude: np.ndarray = option(vector(2), np.zeros(2), doc="initial roll and pitch", unit="rad")
    rates: np.ndarray = option(vector(3), np.zeros(3), doc="initial angular rates", unit="rad/s")

    def check(self, key, ctx):
        if self.yaw is not None and self.yaw_deg is not None:
            raise RecipeError(f"{key}: give yaw or yaw_deg, not both")
        if np.any(np.abs(self.attitude) >= np.pi / 2):
            raise RecipeError(f"{key}.attitude should stay within +-90 degrees (radians) but is "
                              f"{self.attitude.tolist()}")

    def state(self, plant=None) -> np.ndarray:
        x = np.zeros(12)
        x[9:12], x[6:9], x[3:5], x[0:3] = self.position, self.velocity, self.attitude, self.rates
        x[5] = np.deg2rad(self.yaw_deg) if self.yaw_deg is not None else (self.yaw or 0.0)
        return x


@described('string, mapping or null', 'a shipped airframe or {base, <overrides>}')
def _airframe(value, key):
    rb.airframe_from_spec(value, key)
    return value


@dataclass(frozen=True)
class InnerLoopSpec(Spec):
    """``inner_loop:`` gains of the rigid body's inner loops (defaults: :class:`InnerLoop`)."""

    k_v: np.ndarray = option(vector(3, positive=True), np.array(vl.InnerLoop.k_v),
                             doc="velocity-loop proportional gains (x, y, z)", unit="1/s")
    k_i: np.ndarray = option(vector(3, nonnegative=True), np.array(vl.InnerLoop.k_i),
                             doc="velocity-loop integral gains (x, y, z)", unit="1/s^2")
    xi_max: float = option(number(positive=True), vl.InnerLoop.xi_max,
                           doc="bound on the velocity-loop integrator")
    att_wn: float = option(number(positive=True), vl.InnerLoop.att_wn,
                           doc="natural frequency of the attitude loop", unit="rad/s")
    att_zeta: float = option(number(positive=True), vl.InnerLoop.att_zeta,
                             doc="damping ratio of the attitude loop")
    k_r: float = option(number(positive=True), vl.InnerLoop.k_r,
                        doc="yaw-rate loop gain", unit="1/s")
    tilt_max_deg: float = option(number(positive=True), float(np.rad2deg(vl.InnerLoop.tilt_max)),
                                 doc="tilt limit of the inner loop", unit="deg")
    motor_tau: float = option(number(nonnegative=True), 0.0,
                              doc="motor time constant (0: instant)", unit="s")
    drag: np.ndarray = option(vector(3, nonnegative=True), np.array(vl.InnerLoop.drag),
                              doc="linear drag per axis (x, y, z)", unit="1/s")

    def check(self, key, ctx):
        if self.tilt_max_deg >= 80:
            raise RecipeError(f"{key}.tilt_max_deg = {self.tilt_max_deg:g} should be below 80")

    def loop(self, drag_factor: float = 1.0) -> vl.InnerLoop:
        return vl.InnerLoop(tuple(self.k_v), tuple(self.k_i), self.xi_max, self.att_wn,
                            self.att_zeta, self.k_r, float(np.deg2rad(self.tilt_max_deg)),
                            self.motor_tau, tuple(drag_factor * self.drag))


INTERFACES = {"velocity": "velocity", "thrust_attitude": "thrust_attitude", "motor": "motor"}


@dataclass(frozen=True)
class RigidBodyPlantSpec(PlantOptions):
    """``plant: rigid_body`` or ``{type: rigid_body, interface, airframe, <options>}``.

    ``interface: motor`` (the default) flies the 12-state rigid body on four motor thrusts,
    ``input_bias: [4] | thrust_bias`` a fraction of the hover input added to every motor
    (``-0.1``: the motors give 10 % less than hover thrust for the hover command).
    ``interface: velocity`` puts it behind the inner velocity loop of
    :class:`~quadsyn.models.velocity_loop.VelocityLoopPlant` (airframe default ``m100``, gains
    ``inner_loop:``, link delay ``delay_s``); ``interface: thrust_attitude`` behind the inner
    attitude loop of :class:`~quadsyn.models.velocity_loop.AttitudeLoopPlant` ((T, phi, theta)
    in, yaw held at ``psi``). Mismatch factors scale mass, inertia, drag and delays.
    """

    kind: ClassVar = "rigid_body"
    interface: str = option(choice(*INTERFACES), "motor",
                            doc="the inputs the plant takes: velocity, thrust_attitude or motor")
    airframe: Any = option(_airframe, None,
                           doc="a shipped airframe name or {base, <overrides>} (null: default)")
    input_bias: np.ndarray | None = option(vector(4), None,
                                           doc="constant bias added to the 4 inputs")
    thrust_bias: float | None = option(number(), None,
                                       doc="relative thrust bias (e.g. -0.1: 10 % weaker motors)")
    inner_loop: InnerLoopSpec = option(nested(InnerLoopSpec), InnerLoopSpec(),
                                       doc="the velocity and attitude loops of interface velocity")
    delay_s: np.ndarray | None = option(optional(vector(nonnegative=True)), None,
                                        doc="input delay, one for all inputs or one per "
                                            "input", unit="s")
    psi: float = option(number(), 0.0, doc="the known yaw of interface thrust_attitude", unit="rad")
    T_limit: float = option(number(positive=True), 2 * tm.G,
                            doc="normalised thrust limit of interface "
                                "thrust_attitude", unit="m/s^2")

    @property
    def level(self) -> str:
        return INTERFACES[self.interface]

    @property
    def initial_spec(self) -> type[Spec]:
        return {"velocity": VelocityInitial, "thrust_attitude": TranslationalInitial,
                "motor": RigidBodyInitial}[self.interface]

    @property
    def airframe_value(self):
        if self.airframe is not None:
            return self.airframe
        return "m100" if self.interface != "motor" else "default"

    def check(self, key, ctx):
        loop = self.interface != "motor"
        self.check_options(key, takes_wind=loop, velocity_view=self.interface == "velocity",
                           factors=("mass", "inertia", "drag", "delay") if loop else
                           ("mass", "inertia", "delay"))
        if self.input_bias is not None and self.thrust_bias is not None:
            raise RecipeError(f"{key}: give input_bias or thrust_bias, not both")
        if loop and (self.input_bias is not None or self.thrust_bias is not None):
            raise RecipeError(f"{key}: input_bias and thrust_bias apply to interface motor")
        n_in = {"velocity": 4, "thrust_attitude": 3, "motor": 4}[self.interface]
        if self.delay_s is not None and self.delay_s.shape[0] not in (1, n_in):
            raise RecipeError(f"{key}.delay_s has {self.delay_s.shape[0]} values but should "
                              f"have 1 or {n_in} (one per input of interface {self.interface})")
        rb.trim(rb.airframe_from_spec(self.airframe_value, f"{key}.airframe"),
                key=f"{key}.airframe")

    def make(self, source: PlantSource, factors: dict | None = None,
             rng: np.random.Generator | None = None):
        from dataclasses import replace
        key = f"{source.key}.airframe"
        af = rb.airframe_from_spec(self.airframe_value, key)
        fac = {"mass": 1.0, "inertia": 1.0, "drag": 1.0, "delay": 1.0, **(factors or {})}
        if fac["mass"] != 1.0 or fac["inertia"] != 1.0:
            af = replace(af, mass=af.mass * fac["mass"],
                         inertia=tuple(fac["inertia"] * np.asarray(af.inertia)))
        if self.interface == "motor":
            bias = self.input_bias
            if self.thrust_bias is not None:
                bias = self.thrust_bias * rb.trim(af, key=key)[1]
            plant = rb.RigidBodyPlant(af, bias, key=key)
            if self.delay_s is not None:
                plant.delay_s = np.broadcast_to(self.delay_s, (4,)).astype(float)
        elif self.interface == "velocity":
            d = vl.VelocityLoopPlant().delay_s if self.delay_s is None else \
                np.broadcast_to(self.delay_s, (4,)).astype(float)
            plant = vl.VelocityLoopPlant(af, self.inner_loop.loop(fac["drag"]), d)
        else:
            d = np.zeros(3) if self.delay_s is None else \
                np.broadcast_to(self.delay_s, (3,)).astype(float)
            plant = vl.AttitudeLoopPlant(af, self.inner_loop.loop(fac["drag"]), d, self.psi,
                                         T_limit=self.T_limit)
        plant.delay_s = np.asarray(plant.delay_s, float) * fac["delay"]
        return plant

    def disturbance_block(self, source: PlantSource, name: str = "disturbance") -> dict | None:
        """The design model.yaml's block ``name`` (``disturbance`` or ``sensing``)."""
        return None if source.model_yaml is None else source.model_yaml.get(name)


# -- mismatch of an identified model ----------------------------------------------------------
M_LINEAR, M_YAW, C_DIAG = M_INDEX[:3], M_INDEX[3], C_INDEX   # p1 p3 p5 | p8 | p9 p11 p13 p18


def scaled_model(model, factors: dict):
    """The model with M (linear axes: mass, yaw: inertia), C (drag) and delays scaled."""
    import dataclasses
    p = model.params.copy()
    p[list(M_LINEAR)] *= factors.get("mass", 1.0)
    p[M_YAW] *= factors.get("inertia", 1.0)
    p[list(C_DIAG)] *= factors.get("drag", 1.0)
    return dataclasses.replace(model, params=p,
                               delay_s=model.delay_s * factors.get("delay", 1.0))


def stderr_draw(model, doc: dict, scale: float, rng, key: str):
    """The model with every parameter and delay that has a standard error drawn from
    N(value, (scale * stderr)^2) (parameters kept of their sign, delays non-negative)."""
    import dataclasses
    stderr, dstd = doc.get("stderr") or {}, doc.get("stderr_delay_s") or {}
    if not stderr and not dstd:
        raise RecipeError(f"{key}.mismatch: from: stderr needs a model.yaml with stderr "
                          "(an identified model); this model has none")
    p = model.params.copy()
    for i in range(18):                              # a fixed order: p1 ... p18
        s = float(stderr.get(f"p{i + 1}", 0.0) or 0.0)
        z = rng.standard_normal()
        if s > 0:
            p[i] = np.copysign(max(abs(p[i] + scale * s * z), 1e-6 * abs(p[i])), p[i])
    d = model.delay_s.copy()
    for j, a in enumerate(("u_l", "u_m", "u_n", "omega")):
        z = rng.standard_normal()
        d[j] = max(0.0, d[j] + scale * float(dstd.get(a, 0.0) or 0.0) * z)
    return dataclasses.replace(model, params=p, delay_s=d)


def with_latency(plant, latency_s: float):
    """The plant with ``latency_s`` added to every input delay."""
    import dataclasses
    if latency_s <= 0:
        return plant
    delay = np.asarray(getattr(plant, "delay_s", np.zeros(len(plant.input_names))), float)
    if dataclasses.is_dataclass(plant) and type(plant).__dataclass_params__.frozen:
        return dataclasses.replace(plant, delay_s=delay + latency_s)
    plant.delay_s = delay + latency_s
    return plant


# -- the registry -------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlantKind:
    """One recipe plant ``type``: its options, the level it takes, its initial state."""

    spec: type[Spec]
    level: str
    initial: type[Spec]


PLANTS: dict[str, PlantKind] = {
    "model": PlantKind(ModelPlantSpec, "velocity", VelocityInitial),
    "translational": PlantKind(TranslationalPlantSpec, "thrust_attitude", TranslationalInitial),
    "rigid_body": PlantKind(RigidBodyPlantSpec, "motor", RigidBodyInitial),
}


def parse_plant(value, key: str, ctx=None) -> Spec:
    """A scenario's ``plant`` (a type name or a mapping with ``type``) parsed into its spec."""
    return parse_typed({k: p.spec for k, p in PLANTS.items()}, value, key, ctx)


def initial_state(kind: str, value, key: str, plant=None) -> np.ndarray:
    """The state vector of plant ``kind`` (``plant`` itself when its state size depends on it)
    from an ``initial`` mapping (parsed and checked)."""
    return PLANTS[kind].initial.parse(value, key).state(plant)


def plant_level(spec: Spec) -> str:
    """The controller level a parsed plant spec takes (a rigid body's depends on its interface)."""
    return getattr(spec, "level", None) or PLANTS[spec.kind].level


def plant_initial(spec: Spec) -> type[Spec]:
    """The initial-state spec of a parsed plant spec."""
    return getattr(spec, "initial_spec", None) or PLANTS[spec.kind].initial
