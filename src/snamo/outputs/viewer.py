"""A run as one self-contained HTML file: world, knowledge, plans, a timeline, the report.

The file opens offline in a browser (no server, no network): the page and its script
are :file:`viewer.html` (package data), the run is one JSON document, gzip-compressed
and base64-encoded inside it, that the page inflates with the browser's
``DecompressionStream``. Made from exactly what a run folder holds (``trace.jsonl``
records, ``report.json`` and the scenario), so ``snamo run --html`` and ``snamo view``
of the folder it wrote give the same file.

Size (docs/outputs.md): at most :data:`MAX_FRAMES` timeline frames (a longer run keeps
every k-th step and the last; the changes in between are merged into the next kept
frame, so the state at every kept frame is exact), coordinates in millimetres, plan
polylines simplified within 5 mm, and at most :data:`MAX_BYTES` bytes in all: a file
that would be larger is decimated further, and :class:`ViewerTooLarge` is raised if
even that does not fit.
"""

from __future__ import annotations

import base64
import gzip
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely.affinity
from shapely.geometry import LineString, Polygon

from snamo.outputs.replay import KnowledgePolicy, drawn_state, is_multi
from snamo.outputs.style import PALETTE, Palette
from snamo.world.knowledge import Knowledge, KnownObstacle

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult

__all__ = [
    "MAX_BYTES",
    "MAX_FRAMES",
    "RobotTrace",
    "ViewerStats",
    "ViewerTooLarge",
    "build_viewer_data",
    "render_viewer",
    "write_run_viewer",
    "write_viewer",
]

#: The timeline's frame budget: a run with more steps (ticks) is decimated.
MAX_FRAMES = 2000
#: The largest viewer file written, in bytes.
MAX_BYTES = 4 * 1024 * 1024
#: Tolerance of the plan polylines' simplification (m).
SIMPLIFY_M = 0.005
#: Knowledge states, in the order of the codes the page reads.
STATES = ("unknown", "movable", "unmovable", "blacklisted")
#: Plan components, in order (trace ``kind``) and their style names (outputs/style.py).
COMPONENTS = {"c0": "observation", "c1": "transit", "c2": "push", "c3": "transit_after"}
#: The per-goal table: (header, report key, format) in the order ``snamo run`` prints.
GOAL_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("transit", "transit_length", ".2f"),
    ("push", "push_length", ".2f"),
    ("pushes", "pushes", "d"),
    ("taboo", "taboo_intrusions", "d"),
    ("obs", "observations", "d"),
    ("replans", "replans", "d"),
    ("plan s", "planning_time_s", ".3f"),
    ("steps", "steps", "d"),
)


_NO_OUTLINE = Polygon()


class ViewerTooLarge(ValueError):
    """The run does not fit in :data:`MAX_BYTES` even at the coarsest decimation."""


@dataclass(frozen=True)
class RobotTrace:
    """One robot's part of a run: its id, its trace records and its report entry (the
    report itself for a one-robot run)."""

    id: str
    records: Sequence[Mapping[str, Any]]
    report: Mapping[str, Any]


@dataclass(frozen=True)
class ViewerStats:
    path: Path
    bytes: int
    frames: int
    steps: int
    every: int

    def summary(self) -> str:
        dec = f", every {self.every} steps" if self.every > 1 else ""
        return f"{self.frames} frames of {self.steps}{dec}, {self.bytes / 1024:.0f} KiB"


# --------------------------------------------------------------------------- helpers


def _r(v: float) -> float:
    return round(float(v), 3)


def _flat(coords: Any) -> list[float]:
    """``[[x, y], ...]`` (an open ring or a polyline) as ``[x0, y0, x1, y1, ...]`` in mm."""
    a = np.asarray(coords, dtype=float).reshape(-1, 2)
    return [float(v) for v in np.round(a, 3).ravel()]


def _ring(p: Polygon) -> list[float]:
    return _flat(np.asarray(p.exterior.coords)[:-1])


def _simplified(points: Any) -> list[float]:
    a = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(a) > 2:
        a = np.asarray(LineString(a).simplify(SIMPLIFY_M, preserve_topology=False).coords)
    return _flat(a)


def _num(v: Any) -> float | int | None:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        return None
    return v


def _goal_row(g: Mapping[str, Any], label: str) -> dict[str, Any]:
    row: dict[str, Any] = {"goal": label, "reached": bool(g.get("reached"))}
    for _, key, _fmt in GOAL_COLUMNS:
        row[key] = _num(g.get(key))
    if not g.get("reached") and g.get("failure"):
        row["failure"] = str(g["failure"])
    return row


def report_table(report: Mapping[str, Any]) -> dict[str, Any]:
    """The per-goal table of a robot's report entry: one row a goal and an ``all`` row."""
    goals = [g for g in report.get("goals") or [] if isinstance(g, Mapping)]
    rows = [_goal_row(g, str(int(g.get("index", i)) + 1)) for i, g in enumerate(goals)]
    tot = dict(report.get("totals") or {})
    tot.setdefault("goals", len(goals))
    total = _goal_row(tot, "all")
    total["reached_of"] = [tot.get("reached"), tot.get("goals")]
    return {"rows": rows, "total": total}


def _policy(s: Scenario, planner: Mapping[str, Any], name: str) -> KnowledgePolicy:
    social = planner.get("social_movability")
    if not isinstance(social, bool):
        social = name == "snamo"
    r = s.robot
    return KnowledgePolicy(
        social, Knowledge(s.world.bounds, r.movable_classes, r.push_only_classes)
    )


def _social_png(s: Scenario) -> dict[str, Any] | None:
    """The social occupation cost (the report's layer) as a PNG: YlOrRd, 0.8 opaque on
    free cells, transparent on blocked ones, row 0 at the top (north)."""
    from matplotlib import colormaps
    from PIL import Image

    from snamo.social.metrics import PlacementMetrics

    layer = PlacementMetrics(s).layer
    f = layer.frame
    rgba = colormaps["YlOrRd"](np.clip(layer.cost, 0.0, 1.0))
    rgba[..., 3] = np.where(layer.free, 0.8, 0.0)
    img = Image.fromarray((rgba[::-1] * 255).round().astype(np.uint8), "RGBA")
    buf = io.BytesIO()
    img.save(buf, "PNG", optimize=True)
    x1 = f.xmin + f.nx * f.resolution
    y1 = f.ymin + f.ny * f.resolution
    return {
        "png": "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii"),
        "box": [_r(f.xmin), _r(f.ymin), _r(x1), _r(y1)],
    }


# --------------------------------------------------------------------------- one robot's steps


class _RobotSteps:
    """A robot's trace read step by step, with what the page draws at each: pose, the
    plan executed (as :meth:`snamo.outputs.replay.Replay.executing`), goals reached and
    the changes of knowledge, truth and known walls."""

    def __init__(self, s: Scenario, rt: RobotTrace, index: int) -> None:
        header = rt.records[0] if rt.records and rt.records[0].get("type") == "header" else {}
        self.id = rt.id
        self.planner = str(header.get("planner", ""))
        self.dt = float(header.get("dt", 0.1) or 0.1)
        self.policy = _policy(s, rt.report.get("planner") or {}, self.planner)
        self.steps = [r for r in rt.records if r.get("type") == "step"]
        self.plans = [r for r in rt.records if r.get("type") == "plan"]
        if not self.steps:
            raise ValueError(f"the trace of robot {rt.id!r} has no step records")
        goals = rt.report.get("goals") or []
        done = {int(g.get("index", i)) for i, g in enumerate(goals) if g.get("reached")}
        last_of_goal = {int(st["goal"]): p for p, st in enumerate(self.steps)}
        self.reached_at = {p: g for g, p in last_of_goal.items() if g in done}
        self.plans_of_goal: dict[int, list[int]] = {}
        for i, r in enumerate(self.plans):
            self.plans_of_goal.setdefault(int(r["goal"]), []).append(i)
        self.walls = [w.id for w in s.world.walls]
        self.index = index

    def reached(self, p: int) -> list[int]:
        st = self.steps[p]
        out = [int(g) for g in st.get("reached") or []]
        g = self.reached_at.get(p)
        return out if g is None or g in out else [*out, g]

    def executing(self, p: int) -> int:
        """Index of the plan executed at step position ``p``, -1 when none."""
        st = self.steps[p]
        if p == len(self.steps) - 1 or int(st["goal"]) in self.reached(p):
            return -1
        if int(st.get("plan", -1)) >= 0:
            return int(st["plan"])
        best = -1
        for i in self.plans_of_goal.get(int(st["goal"]), []):
            if int(self.plans[i]["step"]) <= int(st["index"]):
                best = i
        return best

    def changes(self, p: int, known: dict[str, Any]) -> list[list[Any]]:
        """The page's change records of step position ``p``; updates ``known`` (id ->
        the known outline's points)."""
        st = self.steps[p]
        out: list[list[Any]] = []
        for k in st.get("knowledge") or []:
            o = KnownObstacle(  # the policy reads the class and flags, not the outline
                str(k["id"]),
                _NO_OUTLINE,
                k.get("class"),
                bool(k.get("complete")),
                bool(k.get("blacklisted")),
                bool(k.get("unidentifiable")),
            )
            known[o.id] = k["polygon"]
            state = STATES.index(drawn_state(self.policy(o)).value)
            out.append(["k", self.index, o.id, state, int(o.complete), _flat(k["polygon"])])
        if "known_walls" in st:
            ids = set(st["known_walls"])
            out.append(["w", self.index, [i for i, w in enumerate(self.walls) if w in ids]])
        pushed = st.get("pushed")
        if pushed:
            out.append(["t", str(pushed["id"]), _flat(pushed["polygon"])])
        for e in st.get("events") or []:
            out.append(["e", self.index, str(e)])
        return out

    def plan_data(self, known_at: Mapping[tuple[int, str], Any]) -> list[dict[str, Any]]:
        out = []
        for r in self.plans:
            comps = [
                [COMPONENTS.get(str(c.get("kind")), "transit"), _simplified(c["points"])]
                for c in r.get("components") or []
                if len(c.get("points") or []) > 0
            ]
            target = None
            act, oid = r.get("action"), r.get("obstacle")
            if r.get("found") and act and oid is not None:
                pts = known_at.get((int(r["step"]), str(oid)))
                if pts is not None:
                    dx, dy = act["direction"]
                    d = float(act.get("distance", 0.0))
                    target = _ring(shapely.affinity.translate(Polygon(pts), dx * d, dy * d))
            cost = r.get("cost")
            out.append(
                {
                    "c": comps,
                    "target": target,
                    "cost": None if cost is None else round(float(cost), 3),
                    "why": str(r.get("why", "")),
                    "reason": str(r.get("reason", "")),
                    "found": bool(r.get("found")),
                }
            )
        return out


# --------------------------------------------------------------------------- the data


def _robot_info(s: Scenario, i: int, rid: str, pal: Palette) -> dict[str, Any]:
    """A robot's drawing: its colours (one robot: the picture colours; several: its own,
    as :meth:`~snamo.outputs.style.Palette.for_robot`), size, sensors and goals."""
    r = s.robots[i]
    own = pal.for_robot(i) if len(s.robots) > 1 else pal
    return {
        "id": rid,
        "fill": own.robot,
        "line": pal.robot_line(i) if len(s.robots) > 1 else pal.robot_edge,
        "goal_colour": own.goal,
        "trail_colour": own.trail,
        "plan_colours": {name: st.colour for name, st in own.plan.as_dict().items()},
        "radius": _r(r.radius),
        "geo": [_r(r.geometric.min_range), _r(r.geometric.max_range), _r(r.geometric.fov)],
        "sem": [_r(r.semantic.min_range), _r(r.semantic.max_range), _r(r.semantic.fov)],
        "goals": [[_r(g.x), _r(g.y), _r(g.yaw)] for g in r.goals],
    }


def build_viewer_data(
    scenario: Scenario,
    report: Mapping[str, Any],
    traces: Sequence[RobotTrace],
    *,
    events: Sequence[Mapping[str, Any]] = (),
    every: int | None = None,
    social: bool | dict[str, Any] = True,
    palette: Palette = PALETTE,
) -> dict[str, Any]:
    """The JSON document the page reads (a run of one robot or several, in priority
    order). ``every``: keep every k-th tick (default: the least k giving at most
    :data:`MAX_FRAMES` frames); ``events``: a multi-robot run's coordination events;
    ``social``: draw the social layer (or the layer's image, already made)."""
    s = scenario
    ids = [r.id for r in s.robots]
    by_id = {t.id: t for t in traces}
    missing = [i for i in ids if i not in by_id]
    if missing:
        raise ValueError(f"no trace of robot(s) {', '.join(missing)}")
    robots = [_RobotSteps(s.for_robot(i), by_id[rid], i) for i, rid in enumerate(ids)]
    multi = len(robots) > 1
    # The timeline: one robot, every trace step; several, every tick some robot recorded.
    if multi:
        idx = [np.array([int(st["index"]) for st in rb.steps]) for rb in robots]
        ticks = sorted({int(t) for ix in idx for t in ix})
        pos = [[max(0, int(np.searchsorted(ix, t, side="right")) - 1) for t in ticks] for ix in idx]
    else:
        ticks = list(range(len(robots[0].steps)))
        pos = [ticks]
    n = len(ticks)
    k = every or max(1, math.ceil(n / MAX_FRAMES))
    kept = sorted({*range(0, n, k), n - 1})
    keep = set(kept)
    coord = {}
    for e in events:
        coord.setdefault(int(e.get("tick", 0)), []).append(
            f"{e.get('kind')} [{', '.join(e.get('robots') or [])}]: {e.get('detail', '')}"
        )
    # Plans' target outlines need the known polygon at the plan's step.
    need = [
        {(int(p["step"]), str(p["obstacle"])) for p in rb.plans if p.get("obstacle")}
        for rb in robots
    ]
    known_at: list[dict[tuple[int, str], Any]] = [{} for _ in robots]
    known: list[dict[str, Any]] = [{} for _ in robots]
    done = [-1] * len(robots)
    frames: dict[str, list[Any]] = {"t": [], "step": []}
    per = [{"pose": [], "plan": [], "goal": [], "reached": [], "action": []} for _ in robots]
    people = _People(s)
    changes: list[list[list[Any]]] = []
    pending: dict[tuple[Any, ...], list[Any]] = {}
    pending_events: list[list[Any]] = []
    for f in range(n):
        for i, rb in enumerate(robots):
            for p in range(done[i] + 1, pos[i][f] + 1):
                for c in rb.changes(p, known[i]):
                    if c[0] == "e":
                        pending_events.append(c)
                    else:  # the newest state of a key wins between kept frames
                        key = tuple(c[:3]) if c[0] == "k" else tuple(c[:2])
                        pending.pop(key, None)
                        pending[key] = c
                st = rb.steps[p]
                for ki, oid in need[i]:
                    if ki == int(st["index"]) and oid in known[i]:
                        known_at[i][(ki, oid)] = known[i][oid]
            done[i] = max(done[i], pos[i][f])
        if multi:
            pending_events += [["c", text] for text in coord.get(ticks[f], [])]
        if f not in keep:
            continue
        ref = robots[0].steps[pos[0][f]]
        tick_t = ticks[f] * robots[0].dt if multi else float(ref["t"])
        frames["t"].append(round(tick_t, 3))
        frames["step"].append(ticks[f] if multi else int(ref["index"]))
        for i, rb in enumerate(robots):
            st = rb.steps[pos[i][f]]
            per[i]["pose"] += [_r(v) for v in st["pose"]]
            per[i]["plan"].append(rb.executing(pos[i][f]))
            per[i]["goal"].append(int(st["goal"]))
            per[i]["reached"].append(rb.reached(pos[i][f]))
            per[i]["action"].append(str(st.get("action", "")))
        # the one crowd, as the robot furthest along at this frame recorded it
        people.add(max((rb.steps[pos[i][f]] for i, rb in enumerate(robots)), key=_index))
        changes.append([*pending.values(), *pending_events[-200:]])
        pending, pending_events = {}, []
    pal = palette
    w = s.world
    hues = pal.class_colours(o.cls for o in w.obstacles.values())
    if multi:
        tables = [{"id": rb.id, **report_table(by_id[rb.id].report)} for rb in robots]
    else:
        tables = [{"id": robots[0].id, **report_table(report)}]
    return {
        "format": "snamo-viewer/1",
        "title": f"{s.name} · {', '.join(sorted({rb.planner for rb in robots}))} · "
        f"seed {report.get('seed', '?')}",
        "bounds": [_r(b) for b in w.bounds],
        "dt": robots[0].dt,
        "steps": n,
        "every": k,
        "colours": {
            "outside": pal.outside,
            "floor": pal.floor,
            "bounds": pal.bounds,
            "wall": pal.wall,
            "taboo": pal.taboo,
            "unseen": pal.unseen,
            "trail": pal.trail,
            "text": pal.text,
            "geometric": pal.geometric,
            "semantic": pal.semantic,
            "goal": pal.goal,
            "tick": pal.goal_tick,
            "knowledge": [pal.knowledge.as_dict()[st] for st in STATES],
            "plan": {name: st.colour for name, st in pal.plan.as_dict().items()},
        },
        "states": list(STATES),
        "walls": [_ring(x.polygon) for x in w.walls],
        "taboo": [_ring(z.polygon) for z in w.taboo_zones],
        "obstacles": [
            {
                "id": o.id,
                "cls": o.cls,
                "fixed": not o.movable,
                "hue": hues.get(o.cls, pal.class_hues[0]),
                "poly": _ring(o.polygon),
            }
            for o in w.obstacles.values()
        ],
        "social": (_social_png(s) if social is True else social) or None,
        "robots": [
            {**_robot_info(s, i, rb.id, pal), "plans": rb.plan_data(known_at[i]), **per[i]}
            for i, rb in enumerate(robots)
        ],
        "frames": frames,
        "people": people.data(pal),
        "changes": changes,
        "columns": [[h, key, fmt] for h, key, fmt in GOAL_COLUMNS],
        "tables": tables,
    }


def _index(st: Mapping[str, Any]) -> int:
    return int(st["index"])


#: Vertices of a personal space outline in the page (the proxemics polygon, coarser).
SPACE_VERTICES = 16


class _People:
    """The people of a run per kept frame: centre, heading, personal space outline
    (:func:`snamo.people.proxemics.personal_space_polygon`, the one definition)."""

    def __init__(self, s: Scenario) -> None:
        self.s = s
        self.ids = [h.id for h in s.humans]
        self.xy: list[list[float | None]] = [[] for _ in self.ids]
        self.heading: list[list[float | None]] = [[] for _ in self.ids]
        self.space: list[list[list[float]]] = [[] for _ in self.ids]

    def add(self, st: Mapping[str, Any]) -> None:
        if not self.ids:
            return
        from snamo.people.proxemics import personal_space_polygon
        from snamo.people.state import SeenHuman

        ps = self.s.people
        by_id = {str(h["id"]): h for h in st.get("humans") or []}
        for j, hid in enumerate(self.ids):
            h = by_id.get(hid)
            if h is None:
                self.xy[j] += [None, None]
                self.heading[j].append(None)
                self.space[j].append([])
                continue
            x, y = float(h["xy"][0]), float(h["xy"][1])
            self.xy[j] += [_r(x), _r(y)]
            self.heading[j].append(round(float(h.get("heading", 0.0)), 3))
            seen = SeenHuman(hid, (x, y), (float(h["v"][0]), float(h["v"][1])), h["radius"], 0.0)
            poly = personal_space_polygon(
                seen, ps.personal_space_m, ps.front_time_s, SPACE_VERTICES
            )
            self.space[j].append(_ring(poly))

    def data(self, pal: Palette) -> dict[str, Any] | None:
        if not self.ids:
            return None
        return {
            "ids": self.ids,
            "radius": [h.radius for h in self.s.humans],
            "xy": self.xy,
            "heading": self.heading,
            "space": self.space,
            "colour": pal.person,
            "edge": pal.person_edge,
            "space_colour": pal.person_space,
            "track": pal.person_track,
        }


# --------------------------------------------------------------------------- the file


def _template() -> str:
    return (files("snamo.outputs") / "viewer.html").read_text(encoding="utf-8")


def render_viewer(data: Mapping[str, Any]) -> str:
    """The page with ``data`` inside (gzip + base64 in a ``<script>`` block)."""
    raw = json.dumps(data, separators=(",", ":"), allow_nan=False).encode("utf-8")
    packed = base64.b64encode(gzip.compress(raw, 9, mtime=0)).decode("ascii")
    title = str(data.get("title", "snamo run"))
    esc = title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    page = _template()
    return page.replace("{{TITLE}}", esc).replace("{{DATA}}", packed)


def _size(n: int) -> str:
    return f"{n / 2**20:.1f} MiB" if n >= 2**20 else f"{n / 1024:.0f} KiB"


def write_viewer(
    scenario: Scenario,
    report: Mapping[str, Any],
    traces: Sequence[RobotTrace],
    path: str | Path,
    *,
    events: Sequence[Mapping[str, Any]] = (),
    max_bytes: int = MAX_BYTES,
) -> ViewerStats:
    """Write the viewer of a run to ``path`` (within ``max_bytes``: decimated further
    until it fits; :class:`ViewerTooLarge` if it never does)."""
    out = Path(path)
    social = _social_png(scenario)  # once, whatever the decimation

    def build(every: int | None) -> tuple[dict[str, Any], bytes]:
        data = build_viewer_data(
            scenario, report, traces, events=events, every=every, social=social
        )
        return data, render_viewer(data).encode("utf-8")

    data, page = build(None)
    if len(page) > max_bytes:
        steps = data["steps"]
        _, least = build(steps)  # one frame: what cannot fit at all is refused now
        if len(least) > max_bytes:
            raise ViewerTooLarge(
                f"the run's viewer would be {_size(len(least))} even with one frame "
                f"(limit {_size(max_bytes)}): the world itself is too large"
            )
        while len(page) > max_bytes:
            data, page = build(min(steps, 2 * data["every"]))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(out.suffix + ".part")
    tmp.write_bytes(page)
    tmp.replace(out)
    return ViewerStats(out, len(page), len(data["frames"]["t"]), data["steps"], data["every"])


def run_traces(
    scenario: Scenario, result: Any
) -> tuple[dict[str, Any], list[RobotTrace], list[dict[str, Any]]]:
    """A run result's report dict, traces (as ``trace.jsonl`` records) and events."""
    report = result.report.to_dict()
    if not is_multi(result):
        return report, [RobotTrace(scenario.robot.id, list(result.trace.records()), report)], []
    entries = {r["id"]: r for r in report["robots"]}
    traces = [
        RobotTrace(rid, list(run.trace.records()), entries[rid]) for rid, run in result.runs.items()
    ]
    events = [
        {"tick": e.tick, "kind": e.kind, "robots": list(e.robots), "detail": e.detail}
        for e in result.events
    ]
    return report, traces, events


def write_run_viewer(
    scenario: Scenario, result: RunResult | Any, path: str | Path, *, max_bytes: int = MAX_BYTES
) -> ViewerStats:
    """The viewer of an in-memory run (``snamo run --html``)."""
    report, traces, events = run_traces(scenario, result)
    return write_viewer(scenario, report, traces, path, events=events, max_bytes=max_bytes)


class RunFolderError(ValueError):
    """A run folder that cannot be viewed: names the file and what is wrong."""


def read_run_folder(
    folder: str | Path, scenario_path: str | Path | None = None
) -> tuple[Scenario, dict[str, Any], list[RobotTrace], list[dict[str, Any]]]:
    """What ``snamo run`` wrote in ``folder``: the scenario (``scenario.yaml``, or
    ``scenario_path``), ``report.json``, ``trace.jsonl`` (one robot) or
    ``trace-<id>.jsonl`` and ``events.jsonl`` (several). Raises :class:`RunFolderError`
    (and the loader's ``ScenarioError`` for a bad scenario file)."""
    from snamo.importers import load_scenario
    from snamo.sim.trace import read_jsonl

    d = Path(folder)
    if not d.is_dir():
        raise RunFolderError(f"{d}: not a folder (give the --out folder of a snamo run)")
    rp = d / "report.json"
    if not rp.is_file():
        raise RunFolderError(f"{rp}: no such file (is {d} the --out folder of a snamo run?)")
    try:
        report = json.loads(rp.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise RunFolderError(f"{rp}: not a JSON report ({e})") from None
    if not isinstance(report, dict) or not isinstance(
        report.get("goals", report.get("robots")), list
    ):
        raise RunFolderError(f"{rp}: not a snamo report (no 'goals' or 'robots' list)")
    sp = Path(scenario_path) if scenario_path is not None else d / "scenario.yaml"
    if not sp.is_file():
        raise RunFolderError(
            f"{sp}: no such file; a run folder written before snamo wrote scenario.yaml "
            "needs the scenario it ran: snamo view DIR --scenario FILE"
        )
    s = load_scenario(sp)

    def trace(path: Path) -> list[dict[str, Any]]:
        if not path.is_file():
            raise RunFolderError(f"{path}: no such file (was the run made with --no-trace?)")
        try:
            return read_jsonl(path)
        except (OSError, UnicodeDecodeError, ValueError) as e:
            raise RunFolderError(str(e)) from None

    if not isinstance(report.get("robots"), list):
        if s.multi_robot:
            raise RunFolderError(f"{sp} has {len(s.robots)} robots but {rp} is of one robot")
        return s, report, [RobotTrace(s.robot.id, trace(d / "trace.jsonl"), report)], []
    entries = {str(r.get("id")): r for r in report["robots"] if isinstance(r, dict)}
    traces = []
    for r in s.robots:
        if r.id not in entries:
            raise RunFolderError(f"{rp}: no entry for robot {r.id!r} of {sp}")
        traces.append(RobotTrace(r.id, trace(d / f"trace-{r.id}.jsonl"), entries[r.id]))
    events: list[dict[str, Any]] = []
    ep = d / "events.jsonl"
    if ep.is_file():
        for n, line in enumerate(ep.read_text(encoding="utf-8").splitlines(), 1):
            if line.strip():
                try:
                    events.append(json.loads(line))
                except json.JSONDecodeError as e:
                    raise RunFolderError(f"{ep}, line {n}: not JSON ({e.msg})") from None
    return s, report, traces, events
