"""The social cost layer in the outputs: pictures, the bag, report.json, summaries."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import shapely
from PIL import Image
from shapely.affinity import translate
from typer.testing import CliRunner

from snamo import load_scenario
from snamo.batch.results import RESULTS_CSV, load_rows
from snamo.batch.summary import summarize, summary_table
from snamo.cli.main import app
from snamo.grid.frame import GridFrame
from snamo.sim import run_scenario
from snamo.social import SocialCostLayer, world_static_polygons
from snamo.social.metrics import PlacementMetrics

runner = CliRunner()


@pytest.fixture(scope="module")
def two_rooms_runs():
    s = load_scenario()
    return s, {p: run_scenario(s, p) for p in ("namo", "snamo")}


# -- report.json --------------------------------------------------------------------------
def test_report_has_placement_cost_and_wall_clearance_per_moved_obstacle(two_rooms_runs) -> None:
    s, runs = two_rooms_runs
    frame = GridFrame.from_bounds(s.world.bounds, s.resolution)
    layer = SocialCostLayer(frame, None, world_static_polygons(s.world))
    seen: list[float] = []
    for name, res in runs.items():
        report = res.report.to_dict()
        moved_any = False
        for gi, g in enumerate(report["goals"]):
            for m in g["moved"]:
                moved_any = True
                # at its final pose at the end of this goal: its start footprint moved by dx, dy
                start = s.world.obstacles[m["id"]].polygon
                if gi == len(report["goals"]) - 1:
                    end = res.truth.obstacles[m["id"]].polygon
                    assert end.equals_exact(translate(start, *_total_shift(report, m["id"])), 1e-9)
                    assert m["placement_cost"] == pytest.approx(layer.placement_cost([end])[0])
                    assert m["wall_clearance"] == pytest.approx(layer.wall_clearance(end))
                # at the end of every goal, checked against an independent distance
                last = max(i for i, st in enumerate(res.trace.steps) if st.goal == gi)
                here = res.trace.steps[last].truth[m["id"]]
                assert m["wall_clearance"] == pytest.approx(clearance_of(s, here), abs=1e-9)
                assert m["placement_cost"] == pytest.approx(layer.placement_cost([here])[0])
                assert m["placement_cost"] > 0.0
                seen.append(m["wall_clearance"])
            assert g["placement_cost"] == pytest.approx(
                sum(m["placement_cost"] for m in g["moved"])
            )
            assert g["wall_clearance"] == pytest.approx(
                sum(m["wall_clearance"] for m in g["moved"])
            )
        assert moved_any, name
        totals = report["totals"]
        assert totals["placement_cost"] == pytest.approx(
            sum(g["placement_cost"] for g in report["goals"])
        )
    assert any(c > 0.05 for c in seen)  # some box ends clear of every wall: not all zero


def clearance_of(s, footprint) -> float:
    """Distance from ``footprint`` to the nearest wall or the world's border, by shapely
    alone (every obstacle of the two-room world is movable: no other static polygon)."""
    x0, y0, x1, y1 = s.world.bounds
    border = shapely.box(x0, y0, x1, y1).exterior
    assert all(o.movable for o in s.world.obstacles.values())
    return min(
        [footprint.distance(border)] + [footprint.distance(w.polygon) for w in s.world.walls]
    )


def _total_shift(report: dict, oid: str) -> tuple[float, float]:
    dx = sum(m["dx"] for g in report["goals"] for m in g["moved"] if m["id"] == oid)
    dy = sum(m["dy"] for g in report["goals"] for m in g["moved"] if m["id"] == oid)
    return dx, dy


def test_namo_leaves_the_box_in_a_costlier_place_than_snamo(two_rooms_runs) -> None:
    """The paper's experiment: NAMO pushes the first box into the other doorway."""
    _, runs = two_rooms_runs
    cost = {p: r.report.goals[0].placement_cost for p, r in runs.items()}
    assert cost["namo"] > cost["snamo"]


# -- pictures -------------------------------------------------------------------------------
def _reddish(path: Path) -> int:
    a = np.asarray(Image.open(path).convert("RGB")).astype(int)
    return int(((a[..., 0] > 200) & (a[..., 1] < 170) & (a[..., 2] < 120)).sum())


def test_show_layer_social_draws_a_heat_map(tmp_path: Path) -> None:
    plain, heat = tmp_path / "plain.png", tmp_path / "heat.png"
    assert runner.invoke(app, ["show", "-o", str(plain), "--dpi", "40"]).exit_code == 0
    res = runner.invoke(app, ["show", "-o", str(heat), "--dpi", "40", "--layer", "social"])
    assert res.exit_code == 0, res.output
    assert _reddish(heat) > _reddish(plain) + 500


def test_unknown_layer_is_a_user_error(tmp_path: Path) -> None:
    res = runner.invoke(app, ["show", "-o", str(tmp_path / "x.png"), "--layer", "sound"])
    assert res.exit_code == 2
    assert "--layer" in res.output and "social" in res.output


def test_run_layer_social_in_png_and_gif(tmp_path: Path) -> None:
    png, gif = tmp_path / "final.png", tmp_path / "run.gif"
    args = ["run", "-o", str(tmp_path), "-q", "--png", str(png), "--gif", str(gif)]
    res = runner.invoke(app, [*args, "--layer", "social", "--every", "20"])
    assert res.exit_code == 0, res.output
    plain = tmp_path / "plain.png"
    res = runner.invoke(app, ["run", "-o", str(tmp_path / "b"), "-q", "--png", str(plain)])
    assert res.exit_code == 0, res.output
    assert _reddish(png) > _reddish(plain) + 500
    with Image.open(gif) as im:
        assert im.n_frames >= 2
        im.seek(0)
        first = tmp_path / "frame0.png"
        im.convert("RGB").save(first)
    assert _reddish(first) > 500


# -- the bag ---------------------------------------------------------------------------------
def test_bag_publishes_the_social_costmap(two_rooms_runs, tmp_path: Path) -> None:
    mcap_reader = pytest.importorskip("mcap.reader")
    decoder = pytest.importorskip("mcap_ros2.decoder")
    from snamo.outputs.mcap_log import TOPICS, write_mcap

    s, runs = two_rooms_runs
    topic = next(t for t in TOPICS if t.name == "/snamo/social_costmap")
    assert topic.latched and topic.msgtype == "nav_msgs/msg/OccupancyGrid"
    path = tmp_path / "run.mcap"
    write_mcap(s, runs["snamo"], path)
    msgs = []
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        for _, _ch, _, m in reader.iter_decoded_messages(topics=["/snamo/social_costmap"]):
            msgs.append(m)
    assert len(msgs) == 1
    m = msgs[0]
    layer = PlacementMetrics(s).layer
    f = layer.frame
    assert (m.info.width, m.info.height) == (f.nx, f.ny)
    assert m.info.resolution == pytest.approx(f.resolution, rel=1e-6)  # float32
    assert (m.info.origin.position.x, m.info.origin.position.y) == pytest.approx((f.xmin, f.ymin))
    data = np.asarray(m.data, dtype=np.int8).reshape(f.ny, f.nx)
    assert np.array_equal(data, layer.occupancy_values())
    assert data.min() >= 0 and data.max() <= 100


# -- batch rows and summaries -------------------------------------------------------------
def test_batch_rows_and_summary_show_placement_cost_per_planner(tmp_path: Path) -> None:
    import snamo

    world = Path(snamo.__file__).parent / "data" / "two_rooms.yaml"
    out = tmp_path / "res"
    args = [str(world), "--planners", "namo,snamo", "--out", str(out), "-q", "-j", "1"]
    res = runner.invoke(app, ["batch", *args])
    assert res.exit_code == 0, res.output
    rows = load_rows(out)
    assert {r["planner"] for r in rows} == {"namo", "snamo"}
    assert all(isinstance(r["placement_cost"], float) for r in rows if r["status"] == "ok")
    s = summarize(rows)
    pc = {p: s["planners"][p]["placement_cost"] for p in ("namo", "snamo")}
    assert pc["namo"]["per_moved"] > pc["snamo"]["per_moved"] > 0.0
    wc = s["planners"]["namo"]["wall_clearance"]["per_moved"]
    assert wc is not None and wc >= 0.0
    assert (out / RESULTS_CSV).exists()
    summary = json.loads(json.dumps(s))  # plain JSON
    assert "placement_cost" in summary["planners"]["snamo"]
    text = _table_text(summary_table(s))
    assert "placement" in text.lower()


def _table_text(table) -> str:
    from rich.console import Console

    console = Console(width=200, record=True)
    console.print(table)
    return console.export_text()
