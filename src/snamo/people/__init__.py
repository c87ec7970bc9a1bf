"""People in the room (issue 22): the paper's levels 2 and 3 of social action planning.

* :mod:`snamo.people.state`: what a scenario says of a person, where a person is,
  what a robot saw (the leaf vocabulary: the scenario model and the robot's knowledge
  import it);
* :mod:`snamo.people.proxemics`: THE definition of personal space (Hall's distances,
  Kirby's asymmetric space), for metrics, promises, planner and drawings;
* :mod:`snamo.people.predict`: where the people a robot saw will be (constant velocity
  over a short horizon, stopped by known walls), for people-aware planning;
* :mod:`snamo.people.crowd`: the pedestrian model (ORCA through ``pyrvo``), stepping
  every person of a run; imported by its module path (it needs the world).
"""

from snamo.people.proxemics import (
    DEFAULT_FRONT_TIME_S,
    DEFAULT_PERSONAL_SPACE_M,
    INTIMATE_M,
    PERSONAL_M,
    SOCIAL_M,
    personal_space_cost,
    personal_space_intrusion,
    personal_space_polygon,
    surface_distance,
)
from snamo.people.state import Activity, HumanSpec, HumanState, SeenHuman

__all__ = [
    "DEFAULT_FRONT_TIME_S",
    "DEFAULT_PERSONAL_SPACE_M",
    "INTIMATE_M",
    "PERSONAL_M",
    "SOCIAL_M",
    "Activity",
    "HumanSpec",
    "HumanState",
    "SeenHuman",
    "personal_space_cost",
    "personal_space_intrusion",
    "personal_space_polygon",
    "surface_distance",
]
