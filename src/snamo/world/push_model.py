"""How a push can go wrong: the push model per obstacle class (issue 23).

The paper's own pushing tests with Pepper: "a garbage bin pushed in a straight
line drifts little", a cardboard box succeeds "when its side is centred on the
robot", and chairs on casters "will need to be accompanied with the arms in some
way to avoid unpredictable drift, but even so, the manipulation could still
fail". Its future work is to "address uncertainty as to manipulation success"
(Levihn et al. 2013). A :class:`PushNoise` puts numbers on that, per class:

* ``drift``: standard deviation of the lateral drift, metres per metre pushed
  (the obstacle slides sideways off the line of the push);
* ``turn_deg``: standard deviation of the rotation, degrees per metre pushed;
* ``slip``: probability per metre pushed that the obstacle leaves the contact
  and the push ends early (a push of L metres slips with probability
  ``1 - (1 - slip) ** L``).

Drift and rotation *rates* are drawn once per push (the obstacle keeps sliding
to the same side while it is pushed, as a box with one sticky corner does), so
after L metres the lateral offset has standard deviation ``drift * L`` and the
rotation ``turn_deg * L``, whatever the simulator's step length. The sampling
(seeded, per run) is :mod:`snamo.sim.push_noise`; this module is the data, read
by the scenario loader (``push_model:`` in ``snamo/1``), the simulator and the
planner (uncertainty-aware planning reads the expected drift and the failure
probability of a push).

A scale ``f`` (``snamo run --push-noise F``) multiplies drift and rotation by
``f`` and the slip *hazard* by ``f``: ``slip_f = 1 - (1 - slip) ** f``, so that 0
is exact pushes, 1 the model, and a slip probability never exceeds 1.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

__all__ = [
    "BUILTIN",
    "BUILTIN_DEFAULT",
    "DEFAULT_KEY",
    "MAX_PUSH_NOISE",
    "PushModel",
    "PushNoise",
    "effective_model",
]

#: The key of the entry that applies to every class not listed.
DEFAULT_KEY = "default"
#: Largest accepted scale of ``--push-noise`` (10 times the model: already absurd).
MAX_PUSH_NOISE = 10.0


@dataclass(frozen=True, slots=True)
class PushNoise:
    """The push model of one class: drift (m/m), turn_deg (deg/m), slip (per m)."""

    drift: float = 0.0
    turn_deg: float = 0.0
    slip: float = 0.0

    def __post_init__(self) -> None:
        for name in ("drift", "turn_deg", "slip"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"push model {name} must be a finite number >= 0 (got {v!r})")
        if self.slip > 1.0:
            raise ValueError(f"push model slip is a probability per metre, <= 1 (got {self.slip})")

    @property
    def exact(self) -> bool:
        """Pushes of this class go exactly where they are planned."""
        return self.drift == 0.0 and self.turn_deg == 0.0 and self.slip == 0.0

    def scaled(self, f: float) -> PushNoise:
        """This model scaled by ``f`` (module doc: slip by its hazard)."""
        if f == 1.0:
            return self
        if f <= 0.0:
            return PushNoise()
        slip = 1.0 if self.slip >= 1.0 else 1.0 - (1.0 - self.slip) ** f
        return PushNoise(self.drift * f, self.turn_deg * f, slip)

    def slip_probability(self, length: float) -> float:
        """Probability that a push of ``length`` metres slips before its end."""
        if length <= 0.0 or self.slip <= 0.0:
            return 0.0
        if self.slip >= 1.0:
            return 1.0
        return 1.0 - (1.0 - self.slip) ** length

    def lateral_std(self, length: float) -> float:
        """Standard deviation of the lateral offset after ``length`` metres pushed (m)."""
        return self.drift * max(length, 0.0)

    def turn_std(self, length: float) -> float:
        """Standard deviation of the rotation after ``length`` metres pushed (radians)."""
        return math.radians(self.turn_deg) * max(length, 0.0)

    def as_dict(self) -> dict[str, float]:
        return {"drift": self.drift, "turn_deg": self.turn_deg, "slip": self.slip}


#: Built-in models in the spirit of the paper's tests with Pepper (module doc): bins
#: and boxes drift little (a box a little more: it needs its side centred), chairs on
#: casters a lot and fail often; any other class (tables, cabinets, imported classes)
#: gets :data:`BUILTIN_DEFAULT`, between the two.
BUILTIN: Mapping[str, PushNoise] = {
    "bin": PushNoise(drift=0.02, turn_deg=2.0, slip=0.01),
    "box": PushNoise(drift=0.03, turn_deg=3.0, slip=0.02),
    "chair": PushNoise(drift=0.20, turn_deg=20.0, slip=0.15),
}
BUILTIN_DEFAULT = PushNoise(drift=0.05, turn_deg=5.0, slip=0.03)


@dataclass(frozen=True)
class PushModel:
    """A push model per obstacle class, and one for every other class (``default``).

    ``classes`` holds the classes a scenario lists (``push_model:``), already
    completed (a key an entry leaves out takes the built-in value of its class);
    ``default`` applies to the others (None: each other class takes its built-in
    model, :data:`BUILTIN`, else :data:`BUILTIN_DEFAULT`).
    """

    classes: tuple[tuple[str, PushNoise], ...] = ()
    default: PushNoise | None = None
    #: The file's own entries, as written (so that writing the scenario back keeps them).
    given: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = field(default=(), compare=False)

    @classmethod
    def builtin(cls) -> PushModel:
        """The built-in model (what ``--push-noise 1`` uses when a scenario has none)."""
        return cls()

    @classmethod
    def from_entries(cls, entries: Mapping[str, Mapping[str, float]]) -> PushModel:
        """The model of a ``push_model:`` mapping (class or ``default`` -> its keys;
        keys left out take the built-in value of that class, or of ``default``)."""
        classes: list[tuple[str, PushNoise]] = []
        default: PushNoise | None = None
        given = []
        for name, keys in entries.items():
            base = BUILTIN.get(name, BUILTIN_DEFAULT)
            noise = PushNoise(
                float(keys.get("drift", base.drift)),
                float(keys.get("turn_deg", base.turn_deg)),
                float(keys.get("slip", base.slip)),
            )
            given.append((name, tuple((k, float(v)) for k, v in keys.items())))
            if name == DEFAULT_KEY:
                default = noise
            else:
                classes.append((name, noise))
        return cls(tuple(sorted(classes)), default, tuple(given))

    def for_class(self, cls: str | None) -> PushNoise:
        """The model of an obstacle of class ``cls`` (None: an unknown class)."""
        for name, noise in self.classes:
            if name == cls:
                return noise
        if self.default is not None:
            return self.default
        return BUILTIN.get(cls or "", BUILTIN_DEFAULT)

    def scaled(self, f: float) -> PushModel:
        """Every class scaled by ``f``."""
        classes = tuple((n, p.scaled(f)) for n, p in self.classes)
        default = self.default.scaled(f) if self.default is not None else None
        if self.default is None:  # the built-ins of the classes not listed, scaled too
            extra = tuple(
                (n, p.scaled(f)) for n, p in BUILTIN.items() if n not in dict(self.classes)
            )
            classes = tuple(sorted(classes + extra))
            default = BUILTIN_DEFAULT.scaled(f)
        return PushModel(classes, default, self.given)

    def table(self, names: Iterable[str]) -> dict[str, dict[str, float]]:
        """The model of each class of ``names`` (and ``default``), as plain dicts."""
        out = {n: self.for_class(n).as_dict() for n in sorted(set(names))}
        out[DEFAULT_KEY] = self.for_class(None).as_dict()
        return out


def effective_model(model: PushModel | None, scale: float | None) -> tuple[PushModel | None, float]:
    """The model a run executes pushes with, and the scale it used.

    ``scale`` None (not given) is 1 when the scenario has a model, else 0 (exact
    pushes, today's behaviour); a scale > 0 without a scenario model uses the
    built-in one. Returns (None, 0.0) for exact pushes."""
    f = (1.0 if model is not None else 0.0) if scale is None else float(scale)
    if not (math.isfinite(f) and 0.0 <= f <= MAX_PUSH_NOISE):
        raise ValueError(f"push noise must be within [0, {MAX_PUSH_NOISE:g}] (got {scale!r})")
    if f == 0.0:
        return None, 0.0
    return (model if model is not None else PushModel.builtin()).scaled(f), f
