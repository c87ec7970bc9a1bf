"""A planning call's set-up, for :class:`~snamo.planners.wu_levihn.WuLevihnPlanner` (a
mixin): the call's state with the grid and the social cost layer synchronised to the
knowledge, how far the field from ``q_r`` must reach, and whether the goal clears the
walls.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import shapely

from snamo.geometry import CONTACT_TOL, Pose
from snamo.planners.call import Call
from snamo.planners.context import ExactIndex
from snamo.planners.fields import goal_field
from snamo.planners.plan import Plan, PlanStats
from snamo.planners.social import TabooLayer
from snamo.world.knowledge import Knowledge, KnownObstacle, Movability
from snamo.world.world import TabooZone

if TYPE_CHECKING:
    from collections.abc import Callable

    from snamo.planners.config import PlannerConfig, RobotModel
    from snamo.planners.context import GridWorld
    from snamo.planners.fields import FieldCache
    from snamo.social import SocialCostLayer


class CallSetup:
    """The set-up methods of the planner (see the module doc)."""

    config: PlannerConfig
    robot: RobotModel
    gw: GridWorld
    clock: Callable[[], float]
    field_cache: FieldCache | None
    _social: SocialCostLayer | None
    _social_settings: dict[str, Any]
    _auto_taboo: tuple[TabooZone, ...]
    movability: Callable[[Knowledge, KnownObstacle], Movability]

    def _new_call(
        self,
        knowledge: Knowledge,
        q_r: Pose,
        q_goal: Pose,
        deadline: float,
        exclude: frozenset[str] = frozenset(),
        stats: PlanStats | None = None,
    ) -> Call:
        """A call's state, with the grid (and the social layer) synchronised to ``knowledge``.
        Building the grid and the social layer counts against the call's budget: a
        call whose budget runs out while it rasterises, or between two stages of the
        layer, is out of time before it plans (the next call goes on from there)."""
        clock, search, limit = self.clock, self.gw.search, self._expansion_limit

        def stop() -> bool:
            return clock() > deadline or (limit is not None and search.expansions >= limit)

        def work(cells: int) -> None:  # the social layer's cells count as search work
            search.expansions += cells

        synced = self.gw.sync(knowledge, stop)
        social = self._sync_social(knowledge, stop, work) if synced else None
        synced = synced and (social is None or social.ready)
        call = Call(
            knowledge,
            ExactIndex(knowledge, self.robot.radius),
            TabooLayer(knowledge.taboo_zones + self._auto_taboo),
            q_r,
            q_goal,
            deadline,
            Plan(reason="no plan found"),
            stats or PlanStats(),
            clock=self.clock,
            exclude=exclude,
            social=social if self.config.social_weight > 0 else None,
            cache=self.field_cache,
            expansion_limit=self._expansion_limit,
            search=self.gw.search,
        )
        call.timed_out = not synced
        return call

    def prepare(self, knowledge: Knowledge) -> None:
        """Build what a plan call in ``knowledge`` needs that does not depend on the
        call's poses, outside any call's clock: the social cost layer of its static map
        (when the planner uses one). The simulator calls it before every plan, as the
        kernels are compiled before any plan; a call not prepared builds it itself,
        within its budget (:meth:`_new_call`)."""
        self._sync_social(knowledge)

    def _sync_social(
        self,
        knowledge: Knowledge,
        stop: Callable[[], bool] | None = None,
        work: Callable[[int], None] | None = None,
    ) -> SocialCostLayer | None:
        """The social cost layer of the static map as the planner's policy sees it
        (walls, and obstacles it deems unmovable), recomputed only when that map
        changed, in stages between which ``stop`` is asked (its ``ready`` says whether
        it is done; :mod:`snamo.social.layer`); with ``auto_taboo``, the cells at or
        above the threshold as taboo zones. None when neither the weight nor auto-taboo
        asks for it."""
        cfg = self.config
        if cfg.social_weight <= 0 and cfg.auto_taboo is None:
            return None
        from snamo.social import SocialCostLayer, SocialCostParams, static_polygons

        if self._social is None:
            params = SocialCostParams(**self._social_settings)
            self._social = SocialCostLayer(self.gw.frame, params, build=False)
        changed = self._social.update(
            static_polygons(knowledge, lambda o: self.movability(knowledge, o)), stop, work
        )
        if not self._social.ready:
            return self._social
        wants_zones = cfg.auto_taboo is not None and cfg.social_placement
        if wants_zones and (changed or not self._auto_taboo):
            assert cfg.auto_taboo is not None
            self._auto_taboo = self._social.taboo_zones(cfg.auto_taboo)
        return self._social

    def _robot_field_limit(self, call: Call) -> float:
        """How far the field from ``q_r`` must reach: every ``c1`` of a plan cheaper
        than the transit plan costs less than the transit's grid cost plus the goal's
        joining segment (at most 2.5 * sqrt(2) cells; 4 taken). That grid cost is read
        from the kept goal field with nothing removed (grid distances are symmetric),
        so the Dijkstra stops there instead of flooding the building (``incremental``
        with ``cost_bound``; else, or with no transit plan, no limit)."""
        cache = self.field_cache
        if cache is None or not self.config.cost_bound or call.nested:
            return call.ceiling if self.config.cost_bound else math.inf
        assert call.start_cell is not None
        # Not on a goal's first call (nothing kept: a Dijkstra more would cost what it
        # saves; it is made there only if an obstacle's field is needed, as a donor);
        # from its second call on, kept and repaired.
        if not cache.knows_goal(call.q_goal.xy):
            call.donor_wanted = True
            return math.inf
        full = goal_field(self.gw, call, (), call.index.segment_clear, cache_key="")
        if full is None:
            return math.inf
        c = float(full.field[call.start_cell[1], call.start_cell[0]])
        return c + 4.0 * self.gw.frame.resolution if math.isfinite(c) else math.inf

    def _goal_clear_of_walls(self, index: ExactIndex, q: Pose) -> bool:
        hits = index.tree.query(
            shapely.points(q.x, q.y), predicate="dwithin", distance=self.robot.radius - CONTACT_TOL
        )
        return not bool((hits < index.n_walls).any())
