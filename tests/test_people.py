"""People in the room (issue 22, part A): scenario entries, the crowd, sensing, the
people promise and the report's people metrics.

The metric oracles recompute distances and personal-space intrusions from the trace
with plain shapely and the formula of docs/design.md ("People"), importing nothing
from snamo.people.
"""

from __future__ import annotations

import copy
import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as hs
from shapely.geometry import Point

from snamo.errors import ScenarioError
from snamo.people.crowd import Crowd, RobotDisc
from snamo.people.state import Activity, HumanState
from snamo.scenario.load import scenario_from_dict
from snamo.scenario.write import scenario_to_dict
from snamo.sim.promises import PromiseViolation
from snamo.sim.simulator import Simulation
from worlds import hall_document

TOL = 1e-3  # the project's contact tolerance, written out (no import from the code)


def _base() -> dict[str, Any]:
    """The hall of tests/worlds.py (a 10 m x 4 m hall split by a wall with a 1.4 m door
    at x = 5) with a box east of the door, nothing push-only, and a walker."""
    d = hall_document()
    d["name"] = "people"
    d["world"]["obstacles"] = [
        {"id": "box", "class": "box", "polygon": [[7, 0.5], [7.6, 0.5], [7.6, 1.1], [7, 1.1]]}
    ]
    del d["robot"]["push_only_classes"]
    d["humans"] = [
        {"id": "h1", "radius": 0.25, "start": [9, 3], "route": [[6, 2.0], [1, 1.0]], "speed": 0.8}
    ]
    return d


BASE: dict[str, Any] = _base()


def scenario(**changes: Any) -> Any:
    d = copy.deepcopy(BASE)
    for k, v in changes.items():
        d[k] = v
    return scenario_from_dict(d)


def human(**kw: Any) -> dict[str, Any]:
    h = {"id": "p", "radius": 0.25, "start": [2, 3], "route": [], "speed": 1.0}
    h.update(kw)
    return h


def problems(humans: list[dict[str, Any]]) -> str:
    with pytest.raises(ScenarioError) as e:
        scenario(humans=humans)
    return str(e.value)


# -- the scenario file -----------------------------------------------------------------------
def test_humans_load_and_write_back() -> None:
    s = scenario(
        humans=[human(id="a", route=[[3, 3], [3, 1]], waits=[1.5, 0], yields=False)],
        people={"personal_space_m": 0.6},
    )
    (h,) = s.humans
    assert h.route == ((3.0, 3.0), (3.0, 1.0)) and h.waits == (1.5, 0.0) and not h.yields
    assert s.people.personal_space_m == 0.6
    again = scenario_from_dict(scenario_to_dict(s))
    assert again.humans == s.humans and again.people == s.people
    assert "humans" not in scenario_to_dict(scenario(humans=[]))


@pytest.mark.parametrize(
    ("entry", "expected"),
    [
        (human(start=[5, 0.5]), "humans[0].start: person 'p' (radius 0.25) at its start"),
        (human(start=[7.3, 0.8]), "stands in obstacle 'box'"),
        (human(start=[1.1, 2.1]), "overlaps the robot"),
        (human(route=[[11, 3]]), "person 'p' (radius 0.25) at the waypoint (11, 3) is not ins"),
        (human(start=[0.1, 3]), "at its start (0.1, 3) is not inside the world bounds"),
        (human(route=[[5, 0.6]]), "cannot stand at the waypoint (5, 0.6)"),
        (human(route=[[8, 3.3]]), "cannot walk straight from (2, 3) to the waypoint (8, 3.3)"),
        (human(speed=0), "humans[0].speed"),
        (human(speed=12), "humans[0].speed"),
        (human(radius=0.01), "humans[0].radius"),
        (human(radius=3), "humans[0].radius"),
        (human(route=[[3, 3]], waits=[1, 2]), "waits has 2 entries but the route has 1 waypoint"),
        (human(waits=[-1]), "humans[0].waits"),
        (human(yield_delay_s=-2), "humans[0].yield_delay_s"),
        (human(id="robot_0"), "duplicate person id 'robot_0' (already a robot id"),
        (human(colour="red"), "humans[0].colour"),
    ],
)
def test_bad_person_entries(entry: dict[str, Any], expected: str) -> None:
    assert expected in problems([entry])


def test_people_overlapping_each_other_and_duplicate_ids() -> None:
    msg = problems([human(id="a"), human(id="b", start=[2.3, 3]), human(id="a", start=[8, 3])])
    assert "humans[1].start: person 'b' (radius 0.25) at its start (2.3, 3) overlaps" in msg
    assert "humans[2].id: duplicate person id 'a'" in msg


# -- the crowd --------------------------------------------------------------------------------
def run_crowd(s: Any, ticks: int, robots: list[RobotDisc] | None = None, seed: int = 0) -> Crowd:
    c = Crowd(s.humans, s.world.copy(), 0.1, seed)
    for _ in range(ticks):
        c.step(0.1, robots or [])
    return c


def test_a_person_walks_their_route_waits_and_stays() -> None:
    s = scenario(humans=[human(start=[1, 3], route=[[4, 3], [4, 1.5]], waits=[2.0, 0.0])])
    c = Crowd(s.humans, s.world.copy(), 0.1)
    arrived = left = None
    for k in range(200):
        c.step(0.1)
        st = c.states["p"]
        if arrived is None and st.activity == Activity.WAITING:
            arrived = k
        if arrived is not None and left is None and st.activity == Activity.WALKING:
            left = k
    st = c.states["p"]
    assert st.activity == Activity.STANDING
    assert math.dist(st.position, (4, 1.5)) <= 0.02 + 1e-9
    assert arrived is not None and left is not None
    assert abs((left - arrived) * 0.1 - 2.0) <= 0.1 + 1e-9  # waited 2 s at the first waypoint
    # walked 3 m at 1 m/s to get there
    assert abs(arrived * 0.1 - 3.0) <= 0.3


def test_crowd_is_deterministic() -> None:
    s = scenario(
        humans=[
            human(id="a", start=[1, 3], route=[[9, 1]]),
            human(id="b", start=[9, 1.3], route=[[1, 3]], speed=1.2),
            human(id="c", start=[3, 1], route=[[3, 3.5], [4.5, 2], [8, 3.5]]),
        ]
    )
    robots = [RobotDisc("r", 5.6, 2.0, 0.3)]
    one, two = run_crowd(s, 150, robots), run_crowd(s, 150, robots)
    assert one.tracks == two.tracks
    assert run_crowd(s, 150, robots, seed=1).tracks != one.tracks  # the seed matters


def test_people_never_move_into_contact() -> None:
    """A robot standing in a person's way, a wall, and other people: at every tick no
    person overlaps anything (the robot never moves: a contact would be the person's)."""
    s = scenario(
        humans=[
            human(id="a", start=[1, 3], route=[[4.5, 2], [9, 2]], speed=1.4),
            human(id="b", start=[9, 2.2], route=[[1, 2.2]], speed=1.4),
            human(id="c", start=[2, 1], route=[[4.5, 2], [8, 2]], speed=1.0),
        ]
    )
    robot = RobotDisc("r", 5.0, 2.0, 0.3)  # in the door
    c = Crowd(s.humans, s.world.copy(), 0.1)
    walls = shapely.union_all([w.polygon for w in s.world.walls])
    box = s.world.obstacles["box"].polygon
    for _ in range(250):
        c.step(0.1, [robot])
        hs = list(c.states.values())
        for i, h in enumerate(hs):
            p = Point(h.position)
            assert math.dist(h.position, (robot.x, robot.y)) >= h.radius + robot.radius - TOL
            assert p.distance(walls) >= h.radius - TOL
            assert p.distance(box) >= h.radius - TOL
            for o in hs[i + 1 :]:
                assert math.dist(h.position, o.position) >= h.radius + o.radius - TOL


def test_a_walker_goes_around_a_standing_person() -> None:
    s = scenario(
        humans=[
            human(id="a", start=[1, 3], route=[[4, 3]], speed=1.0),
            human(id="b", start=[2.5, 3.0], route=[]),
        ]
    )
    c = run_crowd(s, 80)
    assert c.states["b"].position == (2.5, 3.0)  # a standing person holds their place
    assert math.dist(c.states["a"].position, (4, 3)) <= 0.03


def test_asked_person_steps_aside_after_the_delay_and_resumes() -> None:
    s = scenario(humans=[human(id="d", start=[5, 2], route=[], yield_delay_s=1.0)])
    c = Crowd(s.humans, s.world.copy(), 0.1)
    keep = shapely.linestrings([(2, 2), (8, 2)]).buffer(0.3)
    assert c.ask_to_yield("d", None, keep, "robot_0") == "asked d to let robot_0 pass"
    for _ in range(9):
        c.step(0.1)
    assert c.states["d"].position == (5, 2)  # still the delay
    for _ in range(60):
        c.step(0.1)
    st = c.states["d"]
    assert st.activity == Activity.ASIDE
    assert Point(st.position).distance(keep) >= st.radius  # out of the robot's way
    c.release("d")
    for _ in range(60):
        c.step(0.1)
    assert math.dist(c.states["d"].position, (5, 2)) <= 0.03  # back at their place


def test_an_asked_person_steps_aside_away_from_the_robot_not_past_it() -> None:
    """A person standing in the door, asked by the robot waiting west of it (its path
    going east through the door), steps aside beyond the door (away from the robot)
    rather than to the nearer free spot on the robot's side, which they would reach
    only by walking past it (issue 22: the entries of seed 9 with 5 people, asking).
    Oracle: the personal space of docs/design.md ("People"), written out: at no tick
    of the walk does the robot disc enter the person's space (0.45 m beyond both
    discs, plus front_time_s x their speed ahead of them)."""
    s = scenario(humans=[human(id="d", start=[5.0, 2.4], route=[], yield_delay_s=0.5)])
    c = Crowd(s.humans, s.world.copy(), 0.1)
    rob = RobotDisc("robot_0", 4.0, 2.0, 0.25)
    keep = shapely.linestrings([(4.0, 2.0), (9.0, 2.0)]).buffer(0.25 + 0.45)
    c.step(0.1, [rob])
    assert c.ask_to_yield("d", None, keep, "robot_0", 0.45, 1.0) == "asked d to let robot_0 pass"
    least = math.inf
    for _ in range(60):
        c.step(0.1, [rob])
        st = c.states["d"]
        vx, vy = st.velocity
        v = math.hypot(vx, vy)
        ox, oy = rob.x - st.x, rob.y - st.y
        d = math.hypot(ox, oy)
        cos = max(0.0, (ox * vx + oy * vy) / (d * v)) if v > 1e-9 else 0.0
        least = min(least, d - (st.radius + rob.radius + 0.45 + 1.0 * v * cos * cos))
    assert st.activity == Activity.ASIDE
    assert Point(st.position).distance(keep) >= st.radius  # off the robot's path
    assert st.position[0] > 5.2  # beyond the door, not on the robot's side
    assert math.dist(st.position, (4.0, 2.0)) > math.dist((5.0, 2.4), (4.0, 2.0))
    assert least >= 0.0  # the robot never in their space on the way


def test_a_person_who_does_not_yield_stays() -> None:
    s = scenario(humans=[human(id="d", start=[5, 2], route=[], yields=False)])
    c = Crowd(s.humans, s.world.copy(), 0.1)
    keep = shapely.linestrings([(2, 2), (8, 2)]).buffer(0.3)
    assert "does not yield" in c.ask_to_yield("d", None, keep)
    for _ in range(50):
        c.step(0.1)
    assert c.states["d"].position == (5, 2)


# -- the simulator ----------------------------------------------------------------------------
def test_robot_sees_people_in_its_cone_only() -> None:
    s = scenario(humans=[human(id="front", start=[2.5, 2.0]), human(id="behind", start=[0.4, 3.5])])
    sim = Simulation(s)
    events = sim._sense()
    assert "saw person front" in events and set(sim.knowledge.humans) == {"front"}
    seen = sim.knowledge.humans["front"]
    assert seen.position == (2.5, 2.0) and seen.radius == 0.25


def test_occluded_person_is_not_seen() -> None:
    from snamo.sim.options import SimOptions

    s = scenario(humans=[human(id="hidden", start=[6.0, 0.6])])  # behind the low wall
    robot = {**BASE["robot"], "start": [4, 0.6, 0]}
    s = scenario_from_dict({**scenario_to_dict(s), "robot": robot})
    assert "saw person hidden" in Simulation(s)._sense()
    assert "saw person hidden" not in Simulation(s, options=SimOptions(occlusion=True))._sense()


def test_people_promise_fires_on_a_forced_contact() -> None:
    s = scenario(humans=[human(id="x", start=[3, 3])])
    sim = Simulation(s)
    assert sim.crowd is not None
    sim.crowd.states["x"] = HumanState("x", (1.3, 2.0), (0.0, 0.0), 0.25, 0.0)
    with pytest.raises(PromiseViolation, match="robot touches x"):
        sim._check_safety(None)
    # a moved obstacle touching a person
    sim.crowd.states["x"] = HumanState("x", (7.3, 1.3), (0.0, 0.0), 0.25, 0.0)
    sim.pose = type(sim.pose)(6.7, 0.8, 0.0)
    with pytest.raises(PromiseViolation, match="moved obstacle touches x"):
        sim._check_safety("box")


def test_robot_waits_for_a_person_in_the_door_then_passes() -> None:
    """A person stands in the door for 15 s, then walks off: the robot never touches
    them (the promise is checked at every step), waits, and reaches its goal. Planned
    as if nobody were there (``humans=false``), so that the executor's stop is what
    keeps it off the person (people-aware planning waits earlier, outside their
    personal space: tests/test_people_acting.py)."""
    s = scenario(
        humans=[human(id="d", start=[5.0, 2.0], route=[[5.0, 2.0], [8.5, 3.5]], waits=[15, 0])]
    )
    r = Simulation(s, "snamo:humans=false").run()
    g = r.report.goals[0]
    assert g.reached
    assert g.human_wait_s > 0
    assert g.min_human_distance is not None and g.min_human_distance >= -TOL
    assert any("waiting for d" in e for st in r.trace.steps for e in st.events)


def _in_space(x: float, y: float, radius: float, h: Any, space: float, front: float) -> str:
    """ "in", "out" or "?" (within 1 cm of the outline): the robot disc at (x, y) against
    the documented outline ``r_h + space + front * v * max(0, cos)^2`` of ``h``."""
    # densely sample the robot disc (shrunk by the tolerance) against the outline
    ang = np.linspace(0, 2 * math.pi, 720, endpoint=False)
    rr = np.linspace(0, radius - TOL, 12)
    px = x + np.outer(rr, np.cos(ang)).ravel()
    py = y + np.outer(rr, np.sin(ang)).ravel()
    vx, vy = h.velocity
    v = math.hypot(vx, vy)
    phi = np.arctan2(py - h.y, px - h.x) - (math.atan2(vy, vx) if v >= 0.05 else 0.0)
    c = np.maximum(0.0, np.cos(phi))
    reach = h.radius + space + (front * v * c * c if v >= 0.05 else 0.0)
    margin = np.hypot(px - h.x, py - h.y) - reach
    return "in" if margin.min() < -0.01 else "?" if margin.min() < 0.01 else "out"


def _oracle(
    trace: Any, radius: float, space: float, front: float
) -> tuple[float, list[set[str]], list[set[str]]]:
    """Least surface distance, the set of intruded people per step, and per step the
    people whose space already held the robot where it was before the step, by shapely
    on discs and the documented outline."""
    best = math.inf
    per_step, came = [], []
    prev = None
    for st in trace.steps[1:]:  # the goal's first record comes before any step
        rob = Point(st.pose.x, st.pose.y).buffer(radius, quad_segs=256)
        inside, before = set(), set()
        for h in st.humans:
            disc = Point(h.position).buffer(h.radius, quad_segs=256)
            best = min(best, rob.distance(disc) if not rob.intersects(disc) else -1.0)
            state = _in_space(st.pose.x, st.pose.y, radius, h, space, front)
            if state != "out":
                inside.add(h.id if state == "in" else h.id + "?")
            bx, by = prev if prev is not None else (st.pose.x, st.pose.y)
            state = _in_space(bx, by, radius, h, space, front)
            if state != "out":
                before.add(h.id if state == "in" else h.id + "?")
        per_step.append(inside)
        came.append(before)
        prev = (st.pose.x, st.pose.y)
    return best, per_step, came


def test_people_metrics_match_a_plain_computation() -> None:
    s = scenario(people={"personal_space_m": 0.45, "front_time_s": 1.0})
    # people-aware acting keeps out of h1's space here: the plain planner goes close
    r = Simulation(s, "snamo:humans=false").run()
    g = r.report.goals[0]
    assert g.reached
    best, per_step, came = _oracle(r.trace, 0.25, 0.45, 1.0)
    assert g.min_human_distance is not None
    # the robot disc at its centre vs people: the shapely discs differ by < 1e-4 m
    assert abs(max(best, 0.0) - max(g.min_human_distance, 0.0)) <= 1e-3
    if any(any(i.endswith("?") for i in st) for st in per_step):
        pytest.skip("a step lies within 1 cm of the outline: the oracle cannot call it")
    steps_in = sum(1 for st in per_step if st)
    assert g.personal_space_time_s == pytest.approx(steps_in * r.trace.dt)
    entries, by_person, before = 0, 0, set()
    for st, was in zip(per_step, came, strict=True):
        new = st - before
        entries += len(new)
        if any(i + "?" in was for i in new):
            pytest.skip("a step's start lies within 1 cm of the outline: cannot call it")
        by_person += len(new & was)
        before = st
    assert g.personal_space_intrusions == entries
    assert g.personal_space_intrusions_by_person == by_person
    assert entries >= 1  # the scenario does bring the robot close to h1


def test_no_people_no_people_metrics() -> None:
    r = Simulation(scenario(humans=[])).run()
    g = r.report.goals[0]
    assert g.min_human_distance is None and g.personal_space_intrusions == 0
    assert r.report.totals()["min_human_distance"] is None


# -- generated worlds -------------------------------------------------------------------------
def test_no_generated_person_starts_with_a_robot_in_their_space() -> None:
    """A generated person starts with every robot's start outside their whole personal
    space, even as they walk straight at it at their speed (0.45 m beyond both discs
    plus 1 s of their walk: the largest extent of the documented outline): no run starts
    with an entry no robot could avoid (issue 22: seeds 1 and 2 of the people benchmark
    did). Seeded worlds of 5 people, the formula written out."""
    from snamo.worldgen.generator import generate_world

    for seed in range(6):
        s = generate_world(3, 5, (10, 8), seed, humans=5)
        for r in s.robots:
            for h in s.humans:
                gap = math.dist(h.start, (r.start.x, r.start.y)) - h.radius - r.radius
                assert gap >= 0.45 + 1.0 * h.speed, (seed, h.id, gap)


def test_generate_adds_people_to_the_same_world() -> None:
    from snamo.worldgen.generator import generate_world

    base = generate_world(3, 5, (10, 8), 7)
    two = generate_world(3, 5, (10, 8), 7, humans=2)
    five = generate_world(3, 5, (10, 8), 7, humans=5)
    assert not base.humans and len(two.humans) == 2 and len(five.humans) == 5
    assert five.humans[:2] == two.humans  # the first people of a larger crowd
    assert two.world.walls == base.world.walls and two.world.obstacles == base.world.obstacles
    assert two.name.endswith("-2people") and five == generate_world(3, 5, (10, 8), 7, humans=5)
    # the routes are walkable: the loader (through which every generated world goes)
    # refuses a way through a wall; and people do walk them
    c = Crowd(five.humans, five.world.copy(), 0.1)
    for _ in range(100):
        c.step(0.1)
    walked = [h for h in five.humans if h.route]
    assert walked and all(math.dist(c.states[h.id].position, h.start) > 0.3 for h in walked)


# -- outputs ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def people_run() -> tuple[Any, Any]:
    s = scenario()
    return s, Simulation(s).run()


def test_trace_jsonl_carries_the_people(people_run: Any, tmp_path: Any) -> None:
    from snamo.sim.trace import read_jsonl

    _, r = people_run
    recs = read_jsonl(r.trace.write_jsonl(tmp_path / "trace.jsonl"))
    steps = [x for x in recs if x["type"] == "step"]
    assert all(len(x["humans"]) == 1 and x["humans"][0]["id"] == "h1" for x in steps)
    last = r.trace.steps[-1].humans[0]
    assert steps[-1]["humans"][0]["xy"] == [round(last.x, 6), round(last.y, 6)]


def test_png_draws_people_and_their_space(people_run: Any, tmp_path: Any) -> None:
    """The final picture: the person's yellow disc at their last place, and their
    personal space tinted around it; none of it without people."""
    from PIL import Image

    from snamo.outputs.frames import render_final_png
    from snamo.outputs.style import PALETTE, hex_to_rgb

    s, r = people_run
    h = r.trace.steps[-1].humans[0]
    path = tmp_path / "final.png"
    render_final_png(s, r, path)
    from snamo.outputs.frames import Animator

    anim = Animator(s, r)
    row, col = anim.pixel_of(h.x, h.y)
    img = np.asarray(anim.frame(len(r.trace.steps) - 1))[..., :3].astype(int)
    yellow = np.array(hex_to_rgb(PALETTE.person))
    patch = img[row - 4 : row + 5, col - 4 : col + 5]  # (its id is written on it)
    assert (np.abs(patch - yellow).sum(axis=-1) < 40).any()
    assert Image.open(path).size[0] > 100
    # the same run without people draws no person yellow at all
    s0 = scenario(humans=[])
    r0 = Simulation(s0).run()
    img0 = np.asarray(Animator(s0, r0).frame(len(r0.trace.steps) - 1))[..., :3].astype(int)
    assert not (np.abs(img0 - yellow).sum(axis=-1) < 20).any()
    assert (np.abs(img - yellow).sum(axis=-1) < 20).sum() > 30


def test_mcap_has_a_people_topic(people_run: Any, tmp_path: Any) -> None:
    reader_mod = pytest.importorskip("mcap.reader")
    decoder = pytest.importorskip("mcap_ros2.decoder")
    from snamo.outputs.mcap_log import write_mcap

    s, r = people_run
    path = tmp_path / "run.mcap"
    write_mcap(s, r, path)
    people = []
    with path.open("rb") as f:
        reader = reader_mod.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        for _, _ch, _, msg in reader.iter_decoded_messages(topics=["/people"]):
            people.append(msg)
    assert len(people) == len(r.trace.steps)
    last = r.trace.steps[-1].humans[0]
    cyl = [m for m in people[-1].markers if m.ns == "person"]
    assert len(cyl) == 1
    assert abs(cyl[0].pose.position.x - last.x) < 1e-6 and abs(cyl[0].scale.x - 0.5) < 1e-9
    assert any(m.ns == "personal_space" and len(m.points) > 10 for m in people[-1].markers)


def test_mcap_has_people_msgs_people_on_humans(people_run: Any, tmp_path: Any) -> None:
    """/humans carries people_msgs/msg/People (the ROS people stack's message, a custom
    type registered from its .msg text): read back by the mcap ROS 2 decoder from the
    schema in the bag, one message per step, the person's id, position and velocity as
    the trace recorded them."""
    reader_mod = pytest.importorskip("mcap.reader")
    decoder = pytest.importorskip("mcap_ros2.decoder")
    from snamo.outputs.mcap_log import write_mcap

    s, r = people_run
    path = tmp_path / "run.mcap"
    write_mcap(s, r, path)
    msgs, schemas = [], set()
    with path.open("rb") as f:
        reader = reader_mod.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        for schema, _ch, _, msg in reader.iter_decoded_messages(topics=["/humans"]):
            msgs.append(msg)
            schemas.add(schema.name)
    assert schemas == {"people_msgs/msg/People"}
    assert len(msgs) == len(r.trace.steps)
    for k in (0, len(msgs) // 2, len(msgs) - 1):
        want = r.trace.steps[k].humans
        got = msgs[k].people
        assert [p.name for p in got] == [h.id for h in want]
        for p, h in zip(got, want, strict=True):
            assert abs(p.position.x - h.x) < 1e-9 and abs(p.position.y - h.y) < 1e-9
            assert abs(p.velocity.x - h.velocity[0]) < 1e-9
            assert abs(p.velocity.y - h.velocity[1]) < 1e-9
            assert p.reliability == 1.0
            tags = dict(zip(p.tagnames, p.tags, strict=True))
            assert float(tags["radius"]) == pytest.approx(h.radius)
            assert tags["activity"] == str(h.activity)
        assert msgs[k].header.frame_id == "map"
        stamp = msgs[k].header.stamp.sec * 10**9 + msgs[k].header.stamp.nanosec
        assert stamp == round(r.trace.steps[k].t * 1e9)
    # someone walked: velocities are not all zero
    assert any(abs(p.velocity.x) + abs(p.velocity.y) > 0.1 for m in msgs for p in m.people)


def test_compare_png_shows_people_and_their_metrics(people_run: Any) -> None:
    """compare.png: each panel draws the people (their yellow disc where the run left
    them) and a second subtitle line of the people metrics; no such line, and no person
    yellow, without people."""
    from snamo.outputs.compare_png import compare_figure, people_line
    from snamo.outputs.figure import figure_to_rgb
    from snamo.outputs.style import PALETTE, hex_to_rgb

    s, r = people_run
    plain = Simulation(s, "snamo:humans=false").run()
    fig = compare_figure(s, {"plain": plain, "aware": r}, panel_in=3.0, dpi=60)
    maps = [ax for ax in fig.axes if ax.get_title(loc="left")]
    texts = [t.get_text() for ax in maps for t in ax.texts]
    for res in (plain, r):
        line = people_line(res)
        tot = res.report.totals()
        assert line is not None
        assert line.startswith(f"personal-space entries {tot['personal_space_intrusions']} ")
        assert line.endswith(f"closest {tot['min_human_distance']:.2f} m")
        assert any(line in t for t in texts)
    img = figure_to_rgb(fig).astype(int)
    yellow = np.array(hex_to_rgb(PALETTE.person))
    on = np.abs(img - yellow).sum(axis=-1) < 20
    w = img.shape[1]
    boxes = [ax.get_window_extent() for ax in maps]
    for b in boxes:  # each panel has person pixels
        x0, x1 = int(b.x0), int(b.x1)
        assert on[:, max(0, x0) : min(w, x1)].sum() > 10
    s0 = scenario(humans=[])
    r0 = Simulation(s0).run()
    assert people_line(r0) is None
    fig0 = compare_figure(s0, {"snamo": r0}, panel_in=3.0, dpi=60)
    assert not (np.abs(figure_to_rgb(fig0).astype(int) - yellow).sum(axis=-1) < 20).any()
    assert all("personal-space" not in t.get_text() for ax in fig0.axes for t in ax.texts)


def test_a_push_pauses_for_a_person_and_resumes() -> None:
    """A box pushed out of a corridor towards a person who stands there for 25 s: the
    push pauses (the box's sweep would meet them; the promise would fire), resumes once
    they have gone, and the robot reaches its goal."""
    d = {
        "format": "snamo/1",
        "name": "push_near",
        "resolution": 0.05,
        "world": {
            "bounds": [0, 0, 9, 4],
            "walls": [
                {"id": "s", "polygon": [[0, 0], [5, 0], [5, 1.4], [0, 1.4]]},
                {"id": "n", "polygon": [[0, 2.6], [5, 2.6], [5, 4], [0, 4]]},
            ],
            "obstacles": [
                {
                    "id": "box",
                    "class": "box",
                    "polygon": [[2.6, 1.45], [3.2, 1.45], [3.2, 2.55], [2.6, 2.55]],
                }
            ],
        },
        "robot": {
            "radius": 0.25,
            "start": [1, 2, 0],
            "goals": [[8, 2, 0]],
            "movable_classes": ["box"],
            "knows": "everything",
        },
        "humans": [human(start=[5.9, 2.0], route=[[5.9, 2.0], [5.9, 3.6]], waits=[25, 0])],
    }
    # planned as if nobody were there: the executor's stop is what pauses the push
    # (people-aware, the push pauses earlier: tests/test_people_acting.py)
    r = Simulation(scenario_from_dict(d), "snamo:humans=false").run()
    g = r.report.goals[0]
    assert g.reached and g.pushes >= 1 and g.human_wait_s > 5
    steps = r.trace.steps
    paused = [
        i for i in range(1, len(steps))
        if "waiting for p" in steps[i].events and steps[i - 1].action == "push"
    ]  # fmt: skip
    assert paused, "the push never paused for the person"
    assert any(st.action == "push" for st in steps[paused[0] + 1 :])  # it resumed


def test_the_guard_cuts_a_move_into_contact() -> None:
    """The crowd's guard on its own (ORCA bypassed): a move that would overlap a robot,
    a wall or another person is cut short or not made."""
    s = scenario(humans=[human(id="a", start=[2, 2]), human(id="b", start=[2.0, 2.8])])
    c = Crowd(s.humans, s.world.copy(), 0.1)
    c._sync_static()
    robot = RobotDisc("r", 2.6, 2.0, 0.3)  # 0.05 m from a's disc
    a = c.states["a"]
    got = c._guarded(a, (2.1, 2.0), [robot])  # straight into the robot
    assert math.dist(got, (robot.x, robot.y)) >= a.radius + robot.radius - TOL
    assert got[0] > 2.0  # moved as far as it could (a half, quarter, eighth)
    got = c._guarded(a, (2.0, 2.3), [])  # into b
    assert math.dist(got, c.states["b"].position) >= 0.5 - TOL
    a = replace(a, position=(4.5, 2.0))
    assert c._guarded(a, (4.7, 2.0), []) == (4.7, 2.0)  # through the door: free
    a = replace(a, position=(4.5, 1.0))  # 0.05 m from the wall w_low
    got = c._guarded(a, (4.6, 1.0), [])
    wall = s.world.walls[0].polygon
    assert got[0] < 4.6 and Point(got).distance(wall) >= a.radius - TOL  # up to touching


# -- personal space, against the documented formula ------------------------------------------
def _space_margin(rx: float, ry: float, rr: float, h: HumanState, space: float, front: float):
    """Least (distance - outline) over points of the robot disc (shrunk by the contact
    tolerance): negative inside the space; the formula of docs/design.md, sampled."""
    ang = np.linspace(0, 2 * math.pi, 360, endpoint=False)
    rad = np.linspace(0, max(rr - TOL, 0.0), 10)
    px = rx + np.outer(rad, np.cos(ang)).ravel()
    py = ry + np.outer(rad, np.sin(ang)).ravel()
    vx, vy = h.velocity
    v = math.hypot(vx, vy)
    walking = v >= 0.05
    phi = np.arctan2(py - h.y, px - h.x) - (math.atan2(vy, vx) if walking else 0.0)
    c = np.maximum(0.0, np.cos(phi))
    reach = h.radius + space + (front * v * c * c if walking else 0.0)
    return float((np.hypot(px - h.x, py - h.y) - reach).min())


@given(
    theta=hs.floats(-math.pi, math.pi),
    gap=hs.floats(-0.2, 2.5),  # the robot centre from the person's surface, minus rr
    rr=hs.floats(0.15, 0.5),
    hr=hs.floats(0.1, 0.4),
    vx=hs.floats(-1.5, 1.5),
    vy=hs.floats(-1.5, 1.5),
    space=hs.floats(0.0, 1.2),
    front=hs.floats(0.0, 2.0),
)
def test_personal_space_intrusion_is_the_documented_outline(
    theta: float,
    gap: float,
    rr: float,
    hr: float,
    vx: float,
    vy: float,
    space: float,
    front: float,
) -> None:
    from snamo.people.proxemics import personal_space_intrusion

    rx, ry = (hr + rr + gap) * math.cos(theta), (hr + rr + gap) * math.sin(theta)
    h = HumanState("h", (0.0, 0.0), (vx, vy), hr, 0.0)
    margin = _space_margin(rx, ry, rr, h, space, front)
    if abs(margin) < 0.02:  # the 48-gon and the sampling differ from the curve near it
        return
    assert personal_space_intrusion((rx, ry), rr, h, space, front) == (margin < 0)


def test_show_draws_the_people_at_their_start(tmp_path: Any) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from snamo.outputs.render import draw_scenario, new_figure

    s = scenario(humans=[human(id="a", route=[[3, 3], [3, 1]]), human(id="b", start=[8, 3])])
    _, ax = new_figure(s, 6.0, 80.0)
    layers = draw_scenario(ax, s)
    assert "people" in layers and len(layers["people"]) >= 5  # type: ignore[arg-type]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]  # type: ignore[union-attr]
    assert "person (tick: heading)" in labels
    _, ax2 = new_figure(scenario(humans=[]), 6.0, 80.0)
    assert "people" not in draw_scenario(ax2, scenario(humans=[]))


def test_cli_generate_humans(tmp_path: Any) -> None:
    from typer.testing import CliRunner

    from snamo.cli.main import app

    out = tmp_path / "g"
    res = CliRunner().invoke(
        app, ["generate", "-o", str(out), "--rooms", "2", "--obstacles", "2", "--size", "8x6",
              "--humans", "0,2"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    names = sorted(p.name for p in out.glob("*.yaml"))
    assert names == ["gen-r2-o2-8x6-s0-0-2people.yaml", "gen-r2-o2-8x6-s0-0.yaml"]
    res = CliRunner().invoke(app, ["generate", "-o", str(out), "--humans", "x"])
    assert res.exit_code == 2 and "--humans must be a number of people" in res.output


def test_compare_table_shows_people_rows_only_with_people(people_run: Any) -> None:
    from rich.console import Console

    from snamo.cli.report_view import compare_table

    _, r = people_run
    with_people = {"snamo": {"totals": r.report.totals()}}
    con = Console(width=120, record=True)
    con.print(compare_table("t", ["snamo"], with_people))
    text = con.export_text()
    assert "closest to a person (m)" in text and "personal-space entries" in text
    none = {"snamo": {"totals": {**r.report.totals(), "min_human_distance": None}}}
    con = Console(width=120, record=True)
    con.print(compare_table("t", ["snamo"], none))
    assert "closest to a person" not in con.export_text()
