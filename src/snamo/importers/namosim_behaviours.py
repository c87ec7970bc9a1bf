"""namosim's agent behaviours and the snamo planners they map to: the one mapping that
both namosim importers (the SVG form, :mod:`snamo.importers.namosim_agents`, and the
YAML form, :mod:`snamo.importers.namosim_yaml`) use (``docs/format.md``, "namosim
behaviours").

- ``stilman_2005_behavior`` -> ``stilman`` (Stilman & Kuffner 2005, namosim's own agent:
  NAMO's rules, select-connect over free-space components);
- ``wu_levihn_2014_behavior`` -> ``snamo``, or ``namo`` when neither of its
  ``social_*_activated`` switches is on (:func:`planner_of`);
- ``navigation_only_behavior`` -> ``navigation``;
- the sampling behaviours search their paths by RRT; snamo searches a grid, so they map
  to the grid planner with the same rules, with a warning (:data:`SAMPLING`):
  ``stilman_rrt`` and ``stilman_rrt_star_behavior`` -> ``stilman``, ``rrt`` ->
  ``navigation``;
- ``teleop_behavior`` has no planner (:data:`NO_PLANNER`), and unknown types are refused.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = [
    "BEHAVIOURS",
    "NO_PLANNER",
    "SAMPLING",
    "SOCIAL_SWITCHES",
    "behaviour_names",
    "planner_of",
    "sampling_warning",
]

#: namosim behaviour type -> the snamo planner it maps to. Types not here are refused.
BEHAVIOURS: dict[str, str] = {
    "stilman_2005_behavior": "stilman",
    "wu_levihn_2014_behavior": "snamo",
    "navigation_only_behavior": "navigation",
    "stilman_rrt": "stilman",
    "stilman_rrt_star_behavior": "stilman",
    "rrt": "navigation",
}
#: The behaviours that search their paths by sampling: mapped with a warning.
SAMPLING: dict[str, str] = {
    "rrt": "RRT",
    "stilman_rrt": "RRT",
    "stilman_rrt_star_behavior": "RRT*",
}
#: Behaviours that have no snamo planner, and why.
NO_PLANNER: dict[str, str] = {
    "teleop_behavior": "in namosim a person drives that robot with the keyboard",
}
#: ``wu_levihn_2014_behavior``'s switches: with neither on, it plans as NAMO.
SOCIAL_SWITCHES = ("social_movability_evaluation_activated", "social_placement_choice_activated")


def planner_of(kind: str, switch: Callable[[str], bool | None]) -> str:
    """The snamo planner of behaviour ``kind`` (one of :data:`BEHAVIOURS`);
    ``switch(name)``: the value of one of its :data:`SOCIAL_SWITCHES` (None: not given)."""
    planner = BEHAVIOURS[kind]
    if kind == "wu_levihn_2014_behavior":
        planner = "snamo" if any([switch(s) for s in SOCIAL_SWITCHES]) else "namo"
    return planner


def sampling_warning(name: str, kind: str, planner: str) -> str | None:
    """The warning of a sampling behaviour mapped to a grid planner (None: not one)."""
    how = SAMPLING.get(kind)
    if how is None:
        return None
    return (
        f"{name}: namosim's {kind!r} searches its paths by sampling ({how}); snamo's "
        f"{planner} planner searches a grid"
    )


def behaviour_names() -> str:
    """The mapping in one line, for error messages."""
    return ", ".join(f"{k} -> {v}" for k, v in BEHAVIOURS.items()) + (
        " (wu_levihn_2014_behavior -> namo when neither social switch is on)"
    )
