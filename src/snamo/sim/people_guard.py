"""The executor's side of people-aware acting (issue 22, items 2-4): before every step of
a robot in a world with people, wait, pause a push, ask to pass, or re-plan.

Consulted by the goal loop before the coordinator of several robots (answers: None to
go on, events to wait one step, or a new plan), with people-aware planning on (the
executor's own stop, :func:`~snamo.sim.people_step.people_in_the_way`, holds anyway):

1. **Push pause** (people-aware): a push or pull step waits while a person the robot
   sees is within ``push_pause_m`` (surface to surface) of the robot or of the pushed
   obstacle, and resumes when they have gone; with ``ask_to_pass`` the robot asks a
   person who stays there to let it pass.
2. **Re-plan** when a person's prediction moved by more than ``human_replan_m`` since
   the plan was made (or someone new was seen), and the person is near the rest of the
   path (at most once per second of simulated time; never mid-push).
3. **Waiting**: a transit step that would enter a seen person's personal space (the
   one definition, :mod:`snamo.people.proxemics`; a robot already inside may only move
   away) waits; with ``ask_to_pass`` the robot first asks them to let it pass
   (:func:`~snamo.sim.people_step.ask_to_pass`: an event in the trace, counted
   in ``pass_requests``), and again every ``ASK_AGAIN_S``; after ``human_wait_max_s`` of
   waiting it re-plans (reason ``person in the way``).
   **Someone standing in the way for good**: the seconds the robot has waited at the
   border of a *standing* person's space (slower than :data:`STOOD_SPEED`: someone
   shuffling on the spot stands too) are summed per person over the goal (not reset
   by re-plans, give-way moves or other people: walkers who keep coming by do not hide
   the person who never moves; reset only when that person walks or moves away from
   where they stood). After ``human_wait_max_s`` of them the robot plans again with that
   person's whole personal space closed (:attr:`~snamo.planners.people.PeopleAware.
   closed`: an unmovable disc of the planning copy, kept for the rest of the goal while
   they stand there): it takes another way round them, or pushes an obstacle out of
   another passage, if one exists ("h1 stand(s) in the way: another way round"). If none
   does, it passes them (``passing``: their space is no longer waited for, and they are
   planned around as the plain planner does, :attr:`~snamo.planners.people.PeopleAware.
   passing`; the plan's legs still keep as far from them as the people's cost layer pays
   for; the intrusion is counted as any other): waiting for someone who never moves
   would only run the goal into its step limit. With ``human_pass`` false it passes
   them only by a plan whose legs keep out of their space (where the passage leaves
   room, :mod:`~snamo.planners.pass_clear`), else it waits on (and asks, with
   ``ask_to_pass``) and looks again after as long again ("... no pass keeps out of their
   personal space: wait (human_pass=false)"). If not even their body leaves room, it
   waits on and tries again after as long again; if the way round them ends nowhere (no
   plan), they are passed instead, if a plan gets past their bodies. A pass that does not
   get past is given up (:mod:`~snamo.sim.back_out`: held inside their space, the robot
   backs out and waits). With ``ask_to_pass`` it has asked them while waiting (a person
   who yields is no longer standing there). It still never touches them (the executor's
   stop). A walker last seen longer ago than the prediction horizon is in
   none of these rules (:func:`~snamo.people.predict.stale`): where their guess ends, nobody is.

4. **Looking ahead for walkers** (:mod:`snamo.sim.give_way`): before a transit step or
   the start of a push, where the robot will be over the prediction horizon if it goes
   on with its plan is compared with where the walkers it has seen will be (constant
   velocity, stopped at walls), and their personal space there. If going on keeps it
   :data:`~snamo.sim.give_way.SAFE_M` out of every such space, it goes on; else, if
   staying where it is does, it waits ("wait for h1 to pass"); else it gives way: it
   drives to the nearest spot within :data:`~snamo.sim.give_way.REFUGE_M` of grid path
   that keeps it out of their predicted spaces (or as far out as it can), waits there,
   and drives back to go on with its plan ("give way to h1"; the moves are inserted into
   the plan and checked like any other; the way there is checked again at every step,
   :mod:`~snamo.sim.refuge_way`). After :data:`AHEAD_WAIT_MAX_S` of such waits in
   a row it goes on by the other rules for :data:`AHEAD_OFF_S`.

Every step waited for people counts in the goal's ``human_wait_s``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely.affinity
import shapely.ops
from shapely.geometry import LineString, Point

from snamo.people.predict import Prediction, moved_beyond, predict, shifted, sighting_age, stale
from snamo.people.proxemics import STANDING_SPEED
from snamo.planners.people import PeopleAware, PeopleView, Space, predictions_of
from snamo.sim import back_out, give_way, refuge_way
from snamo.sim.people_step import ask_to_pass
from snamo.sim.people_watch import STOOD_M, STOOD_SPEED, Person, Watch
from snamo.sim.people_watch import gap as _gap
from snamo.sim.people_watch import next_xy as _next_xy
from snamo.sim.people_watch import speed as _speed
from snamo.sim.planning import plan_once
from snamo.sim.validity import Exec

if TYPE_CHECKING:
    from snamo.geometry import Pose

#: The robot's simulation (:class:`snamo.sim.simulator.Simulation`, which imports this
#: module: sim/ imports downward only) and its goal state.
Simulation = Any
GoalState = Any

#: Ask a person again after this many seconds of waiting for them.
ASK_AGAIN_S = 4.0
#: A transit step must stay out of a seen person's personal space as it will be over
#: this many seconds (constant velocity): a walker's space moves towards the robot.
LOOK_AHEAD_S = 0.6
#: A push that ends on the border of a standing person's space (the placement rule
#: allows touching it) is not paused for rounding: it may come this much closer (m).
PAUSE_SLACK_M = 0.01
#: The robot stops this far (m) outside a person's personal space when it waits for them.
WAIT_MARGIN_M = 0.25
#: A changed prediction matters when it comes near the next this many metres of path.
RELEVANT_PATH_M = 4.0
#: Look-ahead waits for walkers (module doc, 4) in a row after which the robot goes on
#: by the other rules, and for how long it then does (simulated seconds).
AHEAD_WAIT_MAX_S = 8.0
AHEAD_OFF_S = 3.0
#: Re-plan for a changed prediction at most this often (simulated seconds).
REPLAN_EVERY_S = 2.0
#: A person matters to the rest of the path within this distance of it (beyond their
#: personal space's reach), metres.
NEAR_PATH_M = 0.3


class PeopleGuard:
    """The per-robot guard (module doc). ``sim``: the robot's simulation."""

    def __init__(self, sim: Simulation) -> None:
        cfg = getattr(sim.planner, "config", None)
        self.aware = isinstance(sim.planner, PeopleAware) and bool(getattr(cfg, "humans", True))
        self.pause_m = float(getattr(cfg, "push_pause_m", 1.0))
        self.wait_max_s = float(getattr(cfg, "human_wait_max_s", 10.0))
        #: ``human_pass``: pass someone standing in the way for good when no way avoids
        #: their space (module doc, 3); false: wait on (and ask).
        self.may_pass = bool(getattr(cfg, "human_pass", True))
        self.replan_m = float(getattr(cfg, "human_replan_m", 0.5))
        self.horizon_s = float(getattr(cfg, "human_horizon_s", 3.0))
        self.space = Space.of(sim.scenario)
        #: The robot waits this much farther out than personal space: a person who
        #: starts to walk (their space grows in front) does not reach it at once.
        self.wait_space = dataclasses.replace(
            self.space, personal_space_m=self.space.personal_space_m + WAIT_MARGIN_M
        )
        ask = getattr(sim.options, "ask_to_pass", None)
        self.ask = bool(getattr(sim.scenario.robot, "ask_to_pass", False) if ask is None else ask)
        self.waited_s = 0.0
        self.asked: dict[str, float] = {}
        #: Per goal (module doc, 3): seconds waited at the border of each standing person's
        #: space and where they stood, the people whose whole space the planner keeps
        #: closed (another way), and those whose space the robot no longer waits for.
        self._goal: GoalState | None = None
        self.held_s: dict[str, float] = {}
        self._stood: dict[str, tuple[float, float]] = {}
        self.closed: set[str] = set()
        self.passing: set[str] = set()
        self._record = -1
        self._view: PeopleView | None = None
        self._view_t = 0.0
        self._replan_t = -math.inf
        #: Look-ahead for walkers (module doc, 4): seconds waited for them in a row, the
        #: time until which it is off after too long a wait, the cached wall union.
        self.ahead_waited_s = 0.0
        self._look_off_until = -math.inf
        self._walls_key: tuple[Any, ...] | None = None
        self._walls: Any = None
        self._there: list[Any] = []  # the moves to the last refuge
        self._refuge_moves: list[Any] = []  # ... and back
        #: The people the last wait of :meth:`decide` was for (the goal's report names
        #: them when the goal ends on its limit waiting: failure class ``people``).
        self.waited_for: tuple[str, ...] = ()
        #: What the robot has seen each person do: who may walk on at once.
        self.watch = Watch(self.space.front_time_s)
        self.back = back_out.BackOut()  # a pass held in someone's space: back out

    # -- what the robot knows of people ---------------------------------------------------
    def _seen(self, sim: Simulation, t: float) -> list[Any]:
        """Seen people, each where they are now by their last sighting (constant velocity
        for at most the prediction horizon); a walker last seen longer ago than that is
        somewhere else by now (:func:`~snamo.people.predict.stale`), not waited for."""
        out = []
        for hid in sorted(sim.knowledge.humans):
            h = sim.knowledge.humans[hid]
            if stale(h, t, self.horizon_s):
                continue
            age = sighting_age(h, t, self.horizon_s)
            x = h.position[0] + h.velocity[0] * age
            y = h.position[1] + h.velocity[1] * age
            out.append(Person(hid, (x, y), h.velocity, h.radius))
        return out

    # -- the decision ---------------------------------------------------------------------
    def decide(
        self, sim: Simulation, gi: int, goal: Pose, ex: Exec, g: GoalState
    ) -> Exec | list[str] | None:
        t = sim.step_index * sim.dt
        if ex.record != self._record:  # a new plan: what it knew of people
            self._record = ex.record
            self._view = getattr(sim.planner, "view", None)
            self._view_t = t
        if not ex.plan.found and self.closed:
            # the other way round a standing person ends nowhere: pass them instead (not
            # through the failed-plan memory: opening a space is not new knowledge)
            ids = sorted(self.closed)
            self._close(sim, set())
            return self._pass_them(sim, gi, goal, g, ids, set(), f"no way round {', '.join(ids)}")
        if ex.done or not ex.plan.found:
            self._release_all(sim)
            return None
        if not self.aware or not sim.knowledge.humans:
            return None
        if g is not self._goal:  # a new goal: wait for everyone again
            self._goal, self.held_s, self._stood = g, {}, {}
            self.watch.new_goal()
            self._close(sim, set())
            self._pass(sim, set())
        m = ex.current
        self.watch.update(sim.knowledge.humans)
        self.watch.involved = set()
        seen = self._seen(sim, t)
        self._forget_walkers(sim, seen)
        self.back.forget(seen)
        held = [] if ex.pushing else self.back.held(sim, ex, seen, self.space, t)
        if held:  # held in a standing person's space (a pass that does not get past)
            return back_out.back_out(self, sim, ex, t, held)
        if m.op in ("push", "turn"):
            near = self._near_push(sim, ex, m, seen)
            if near:
                events = [f"push paused for {', '.join(near)}"]
                standing = [h.id for h in seen if h.id in near and _speed(h) < STANDING_SPEED]
                events += self._ask(sim, ex, standing, t)
                return self._waited(sim, g, events, near)
            if not ex.pushing:  # before a push starts: not into a walker's way
                return self._look_ahead(sim, ex, g, t, seen)
            return None
        if not ex.pushing and t - self._replan_t >= REPLAN_EVERY_S:
            why = self._prediction_changed(sim, ex, t)
            if why is not None:
                self._replan_t = t
                return sim._make_plan(gi, goal, why, g)
        if m.op not in ("move", "rotate"):
            return None
        blocking = self._blocking(sim, ex, seen, t)
        ahead = self._look_ahead(sim, ex, g, t, seen, waiting=bool(blocking))
        if ahead is not None:
            return ahead
        if ex.current is not m:  # a refuge was inserted: its first move is checked
            m = ex.current
            blocking = self._blocking(sim, ex, seen, t)
        if m.op != "move":
            return None
        if not blocking:
            self.waited_s = 0.0
            return None
        # standing: also someone shuffling on the spot (the crowd model keeps people
        # standing at the end of their route off the robot: they move a little)
        standing = [h for h in seen if h.id in blocking and _speed(h) < STOOD_SPEED]
        for h in standing:
            self.held_s[h.id] = self.held_s.get(h.id, 0.0) + sim.dt
            self._stood.setdefault(h.id, h.position)
        for_good = sorted(
            h.id for h in standing if self.held_s[h.id] >= self.wait_max_s - 1e-9
            and h.id not in self.closed and h.id not in self.passing
        )  # fmt: skip
        if for_good:
            self.waited_s = 0.0
            self._replan_t = t
            return self._another_way(sim, gi, goal, g, for_good)
        if self.waited_s >= self.wait_max_s:
            self.waited_s = 0.0
            self._replan_t = t
            return sim._make_plan(gi, goal, "person in the way", g)
        events = [f"wait for {', '.join(blocking)} (personal space)"]
        events += self._ask(sim, ex, blocking, t)
        return self._waited(sim, g, events, blocking)

    # -- someone standing in the way for good (module doc, 3) -----------------------------
    def _another_way(
        self, sim: Simulation, gi: int, goal: Pose, g: GoalState, ids: list[str]
    ) -> Exec:
        """A plan with the whole personal space of ``ids`` closed if one avoids it (the
        robot takes it), else pass them: a plan that no longer waits for their space, if
        one gets past their bodies (else the robot waits on and tries again later)."""
        who = ", ".join(ids)
        self._close(sim, self.closed | set(ids))
        # not through the failed-plan memory: closing a space is not new knowledge
        alt = plan_once(sim, gi, goal, "person standing in the way", g, planner=sim.planner)
        if alt.plan.found and not set(alt.plan.blocked_by) & self.closed:
            sim.people_events.append(f"{who} stand(s) in the way: another way round")
            return alt
        # no way round all of them: pass them, those whose space was closed before too
        # (the other way they made the robot take may end at ``ids``)
        was_closed = self.closed - set(ids)
        self._close(sim, set())
        return self._pass_them(sim, gi, goal, g, ids, was_closed, f"{who} stand(s) in the way")

    def _pass_them(
        self, sim: Simulation, gi: int, goal: Pose, g: GoalState, ids: list[str],
        was_closed: set[str], why: str,
    ) -> Exec:  # fmt: skip
        """Pass ``ids`` (and the spaces ``was_closed``) if a plan gets past their bodies,
        no pass of them failed (:mod:`~snamo.sim.back_out`) and, with ``human_pass``
        false, the plan keeps out of their space; else wait on (and ask),
        ``was_closed`` closed again, and try again after as long again. ``why``: "no way
        round ..." (the way round them ended nowhere: a plan not through the failed-plan
        memory, opening a space is not new knowledge) or "... stand(s) in the way"."""
        was_passing = set(self.passing)
        round_ = why.startswith("no way round")
        failed = set(ids) & self.back.unpassable.keys()  # a pass of them did not get past
        passed = (was_passing | was_closed | set(ids)) - failed
        self._pass(sim, passed)
        ex = self._plan_again(sim, gi, goal, g, round_)
        # nothing gets past them as they stand (a plan as if they stepped aside), or
        # (human_pass=false) the pass would enter their space, where no leg keeps out
        through = bool(failed) or getattr(sim.planner, "through_bodies", False)
        enters = not self.may_pass and bool(getattr(sim.planner, "pass_enters", False))
        if through or enters:
            self._close(sim, was_closed)
            self._pass(sim, was_passing)
            for hid in ids:
                self.held_s[hid] = 0.0
            if through:
                more = f" and {'a pass did not get past' if failed else 'nothing gets past'}: wait"
            else:
                more = " and no pass keeps out of their personal space: wait (human_pass=false)"
            sim.people_events.append(why + more)
            return ex
        more = ": passing" if round_ else " and no other way avoids their personal space: passing"
        sim.people_events.append(why + more)
        return ex

    @staticmethod
    def _plan_again(sim: Simulation, gi: int, goal: Pose, g: GoalState, round_: bool) -> Exec:
        """A plan for a person standing in the way: after a way round that ended nowhere
        (``round_``) not through the failed-plan memory (opening a space is not new
        knowledge), else as any re-plan."""
        if round_:
            return plan_once(sim, gi, goal, "person standing in the way", g, planner=sim.planner)
        return sim._make_plan(gi, goal, "person standing in the way", g)

    def _close(self, sim: Simulation, ids: set[str]) -> None:
        """Keep the whole personal space of ``ids`` closed to the planner."""
        self.closed = set(ids)
        if isinstance(sim.planner, PeopleAware):
            sim.planner.closed = frozenset(ids)

    def _pass(self, sim: Simulation, ids: set[str]) -> None:
        """Pass ``ids`` by (no longer wait for their space), planned as the plain planner
        does: their body with the contact gap only."""
        self.passing = set(ids)
        if isinstance(sim.planner, PeopleAware):
            sim.planner.passing = frozenset(ids)

    def _forget_walkers(self, sim: Simulation, seen: list[Any]) -> None:
        """A person counted as standing who walks, or is away from where they stood, is
        no longer: their seconds are cleared, their space opened and waited for again."""
        gone = set()
        for h in seen:
            at = self._stood.get(h.id)
            if at is None:
                continue
            if _speed(h) >= STOOD_SPEED or math.dist(at, h.position) > STOOD_M:
                gone.add(h.id)
        if not gone:
            return
        for hid in gone:
            self.held_s.pop(hid, None)
            self._stood.pop(hid, None)
        if self.passing & gone:
            self._pass(sim, self.passing - gone)
        if self.closed & gone:
            self._close(sim, self.closed - gone)

    # -- parts ----------------------------------------------------------------------------
    def _blocking(self, sim: Simulation, ex: Exec, seen: list[Any], t: float) -> list[str]:
        """The people whose personal space the next move would enter (module doc, 3),
        for someone who may walk on at once the space they would then have
        (:meth:`~snamo.sim.people_watch.Watch.may_walk`)."""
        m = ex.current
        if m.op != "move":
            return []
        nx, ny = _next_xy(sim, m)
        x, y, r = sim.pose.x, sim.pose.y, sim.radius
        blocking = []
        ticks = max(1, math.ceil(LOOK_AHEAD_S / sim.dt))
        for h in seen:
            # where their space will be over the next ticks (constant velocity): the
            # robot does not step where a walker's space is about to be
            later = [h.after(k * sim.dt) for k in range(ticks + 1)]
            # a margin for a walker (their space grows as they go) and for whom the plan
            # waits; the space itself for anyone else
            if h.id in self.passing and not (
                any(m is g for g in self._refuge_moves)  # a give-way move does not pass them
                and not self.space.intrudes((x, y), r, h)
                and self.space.intrudes((nx, ny), r, h)
            ):
                continue  # waited for in vain: passed (never touched: the executor's stop)
            if any(m is b for b in self.back.moves) and self.space.intrudes((x, y), r, h):
                continue  # backing out of their space (back_out): it leaves it
            # to a refuge: held by their space itself (refuge_way), not the wider margins
            to_refuge = refuge_way.holds_by_space(self, m)
            wide = _speed(h) >= STANDING_SPEED or h.id in ex.plan.blocked_by
            space = self.wait_space if wide and not to_refuge else self.space
            pausing = not to_refuge and self.watch.pausing(h, t)
            if pausing:  # the space they have once they walk on
                later = [self.watch.may_walk(h, give_way.SAFE_M + give_way.BETTER_M)]
                space = self.space
            if not any(space.intrudes((nx, ny), r, p) for p in later):
                continue
            d_now = math.hypot(x - h.position[0], y - h.position[1])
            if math.hypot(nx - h.position[0], ny - h.position[1]) > d_now + 1e-9 and (
                self.space.intrudes((x, y), r, later[0])
                or not any(self.space.intrudes((nx, ny), r, p) for p in later[:2])
            ):
                continue  # stepping away is allowed, unless it enters their space itself
            blocking.append(h.id)
            if pausing:
                self.watch.involved.add(h.id)
        return blocking

    def _predictions(self, sim: Simulation, t: float) -> list[Prediction]:
        """Every seen person's prediction from now (module doc, 4), stopped at known walls
        (their union cached per set of walls)."""
        k = sim.knowledge
        key = tuple(w.polygon for w in k.walls.values())  # held: their ids stay theirs
        if self._walls_key is None or [*map(id, key)] != [*map(id, self._walls_key)]:
            self._walls_key = key
            self._walls = (
                shapely.union_all([w.polygon for w in k.walls.values()]) if k.walls else None
            )
        out = []
        for hid in sorted(k.humans):
            if hid in self.passing:
                continue
            h = k.humans[hid]
            if stale(h, t, self.horizon_s):
                continue
            age = sighting_age(h, t, self.horizon_s)
            # a walker slowed down walks on at their pace (people_watch)
            hp = Person(hid, h.position, self.watch.at_pace(hid, h.velocity), h.radius)
            out.append(predict(hp, self.horizon_s, age_s=age, walls=self._walls))
        return out

    def _look_ahead(
        self,
        sim: Simulation,
        ex: Exec,
        g: GoalState,
        t: float,
        seen: list[Any],
        waiting: bool = False,
    ) -> list[str] | None:
        """Keep out of where walkers will be (module doc, 4): None to go on with the plan
        (or with the refuge just inserted into it), or the events of a wait. A robot
        about to wait also keeps out of the space of the people who may walk on at once
        (:mod:`~snamo.sim.people_watch`): it waits, or gives way, out of it."""
        if t < self._look_off_until:
            return None
        preds = self._predictions(sim, t)
        x, y, r = sim.pose.x, sim.pose.y, sim.radius
        speed = sim.step_length / sim.dt
        walkers = [
            p
            for p in preds
            if p.speed >= STANDING_SPEED
            and math.dist(p.now, (x, y))
            <= (p.speed + speed) * self.horizon_s + p.radius + r + self._reach(p) + 0.5
        ]
        pausing = self.watch.predictions(
            [h for h in seen if h.id not in self.passing], t, (x, y), self.horizon_s,
            give_way.REFUGE_M + r + self.space.personal_space_m, self._walls,
        )  # fmt: skip
        if not walkers and not pausing:
            self.ahead_waited_s = 0.0
            return None
        smp = give_way.samples(walkers + pausing, self.horizon_s)
        ps, ft = self.space.personal_space_m, self.space.front_time_s
        rate = float(sim.options.rotation_step) / sim.dt
        here = np.repeat([[x, y]], len(smp.times), axis=0)
        stay = give_way.least(give_way.margins(here, r, smp, ps, ft))

        def going_on() -> float:  # waiting for someone (rules below), the robot stays
            if waiting:
                return stay
            plan = give_way.planned_positions(
                x, y, sim.pose.yaw, ex.motions[ex.i :], smp.times, speed, rate
            )
            return give_way.least(give_way.margins(plan, r, smp, ps, ft))

        go = going_on()
        if go >= give_way.SAFE_M:
            self.ahead_waited_s = 0.0
            return None
        j = refuge_way.on_the_way(self, ex)
        if j is not None and not any(ex.current is b for b in self.back.moves):
            # on its way to a refuge: it gets there while that is worth it (refuge_way)
            if refuge_way.worth_going_on(sim, ex, self, j, smp, stay, waiting):
                return None
            refuge_way.drop(self, ex, j, (x, y))  # not worth it now: the rules below again
            sim.people_events.append(f"refuge given up for {', '.join(dict.fromkeys(smp.ids))}")
            go = going_on()
        elif j is not None:
            return None  # backing out of someone's space (back_out): it gets out
        who = ", ".join(dict.fromkeys(smp.ids))
        if stay < give_way.SAFE_M and ex.current.op in ("move", "rotate"):
            # a refuge out of everyone's space: the people who stand count too
            near = [
                p
                for p in preds
                if p.speed >= STANDING_SPEED
                or math.dist(p.now, (x, y)) <= give_way.REFUGE_M + p.radius + r + self._reach(p)
            ] + pausing
            got = back_out.refuge(sim, give_way.samples(near, self.horizon_s), self.space, stay)
            if got is not None and got.margin > max(stay, go) + give_way.BETTER_M:
                refuge_way.insert(self, ex, sim, got.path)
                self.watch.involved |= {p.id for p in pausing}
                self.watch.spend(sim.dt)
                self.ahead_waited_s = 0.0
                sim.people_events.append(f"give way to {who}")
                return None
        if waiting or go >= stay:
            return None  # the wait below, or going on keeps it farther out than staying
        if self.ahead_waited_s >= AHEAD_WAIT_MAX_S:
            # walkers who keep coming its way (or a prediction that stays wrong): go on
            # as before, the wait rules below still hold
            self.ahead_waited_s = 0.0
            self._look_off_until = t + AHEAD_OFF_S
            return None
        self.ahead_waited_s += sim.dt
        self.watch.involved |= {p.id for p in pausing}
        return self._waited(sim, g, [f"wait for {who} to pass"], smp.ids)

    def _reach(self, p: Prediction) -> float:
        return self.space.personal_space_m + self.space.front_time_s * p.speed

    def _waited(
        self, sim: Simulation, g: GoalState, events: list[str], ids: Iterable[str]
    ) -> list[str]:
        """Wait one step for the people ``ids`` (the goal loop spends it:
        ``human_wait_s``; :attr:`waited_for`)."""
        self.waited_for = tuple(dict.fromkeys(ids))
        self.waited_s += sim.dt
        self.watch.spend(sim.dt)
        return events

    def _near_push(self, sim: Simulation, ex: Exec, m: Any, seen: list[Any]) -> list[str]:
        """People this push step would bring closer than they are: a person walking
        within the pause distance of the robot or the held obstacle, or anyone the step
        would bring within their personal space (the plan keeps a push's end out of it;
        a person may have come). A step taking the obstacle away from people goes on.
        The bodies a chain push may push ahead (``Action.chained``) count as held ones,
        as if each moved with the step (more pauses than the chain makes, never fewer)."""
        oid = m.obstacle
        act = ex.plan.action
        ids = [oid, *(act.chained if act is not None else ())]
        polys = [sim.knowledge.obstacles[i].polygon for i in ids if i in sim.knowledge.obstacles]
        poly = shapely.union_all(polys) if polys else None
        x, y = sim.pose.x, sim.pose.y
        nx, ny = _next_xy(sim, m)
        moved = None if poly is None else shapely.affinity.translate(poly, nx - x, ny - y)
        out = []
        for h in seen:
            now = _gap(x, y, poly, h, sim.radius)
            walking = _speed(h) >= STANDING_SPEED
            if walking and now >= self.pause_m:
                continue
            then = _gap(nx, ny, moved, h.after(sim.dt), sim.radius)
            near = self.pause_m if walking else self.space.personal_space_m
            if then < now - 1e-9 and then < near - PAUSE_SLACK_M:
                out.append(h.id)
        return out

    def _ask(self, sim: Simulation, ex: Exec, ids: list[str], t: float) -> list[str]:
        """Ask ``ids`` to let the robot pass (``ask_to_pass``), once per :data:`ASK_AGAIN_S`."""
        if not self.ask or getattr(sim, "crowd", None) is None:
            return []
        events = []
        # out of its way, with the margin kept from people it waits for: it then passes them
        keep = self._rest_of_path(sim, ex).buffer(sim.radius + self.wait_space.personal_space_m)
        sp = self.space
        for hid in ids:
            last = self.asked.get(hid)
            if last is not None and t - last < ASK_AGAIN_S:
                continue
            self.asked[hid] = t
            events.append(ask_to_pass(sim, hid, keep, sp.personal_space_m, sp.front_time_s))
        return events

    def _release_all(self, sim: Simulation) -> None:
        crowd = getattr(sim, "crowd", None)
        if crowd is not None:
            for hid in self.asked:
                crowd.release(hid)
        self.asked.clear()

    def _rest_of_path(self, sim: Simulation, ex: Exec, within: float | None = None) -> Any:
        """The rest of the plan's path from the robot (its first ``within`` metres)."""
        pts = [(sim.pose.x, sim.pose.y)] + [(m.x, m.y) for m in ex.motions[ex.i :]]
        pts = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
        if len(pts) == 1:
            return Point(pts[0])
        line = LineString(pts)
        if within is not None and line.length > within:
            return shapely.ops.substring(line, 0.0, within)
        return line

    def _prediction_changed(self, sim: Simulation, ex: Exec, t: float) -> str | None:
        """Why the plan should be made again for people (module doc, 3), or None."""
        preds = predictions_of(sim.knowledge, self.horizon_s)
        if not preds:
            return None
        old = {p.id: p for p in (self._view.predictions if self._view is not None else ())}
        path = self._rest_of_path(sim, ex, RELEVANT_PATH_M)
        for p in preds:
            reach = p.radius + self.space.personal_space_m + sim.radius + NEAR_PATH_M
            reach += self.space.front_time_s * p.speed
            if path.distance(p.swept()) > reach:
                continue  # far from where the robot goes
            if p.heading is None and p.id not in old and path.distance(Point(*p.now)) > reach:
                continue
            before = old.get(p.id)
            if before is None:
                return "person seen"
            if moved_beyond(shifted(before, t - self._view_t), p, self.replan_m):
                return "person moved"
        return None
