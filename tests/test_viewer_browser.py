"""The HTML run viewer in a real browser: Debian's Chromium driven headless by
playwright (the system browser: no browser is downloaded). The page loads with no
console error, the slider puts the robot at the trace's pose of that step (in the data
drawn and in the pixels), the toggles change what is drawn, and the goal table shows
report.json. Skipped, saying why, only where Chromium or playwright is missing
(.ci/run installs both)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from snamo.cli.main import app
from snamo.outputs.style import PALETTE, hex_to_rgb
from snamo.sim.trace import read_jsonl

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = next(
    (p for p in (shutil.which("chromium"), "/usr/bin/chromium") if p and Path(p).exists()), None
)

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
if CHROMIUM is None:
    pytest.skip(
        "no Chromium here (apt-get install chromium): the viewer's browser tests are skipped",
        allow_module_level=True,
    )

runner = CliRunner()


@pytest.fixture(scope="module")
def browser() -> Any:
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("browser")
    res = runner.invoke(app, ["run", "-q", "-o", str(d / "out"), "--html", str(d / "run.html")])
    assert res.exit_code == 0, res.output
    return d


class Page:
    """A viewer file open in a fresh page; ``errors``: console errors and page errors."""

    def __init__(self, browser: Any, path: Path) -> None:
        self.page = browser.new_page(viewport={"width": 1280, "height": 900})
        self.errors: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(path.as_uri())
        self.page.wait_for_function("window.snamo && window.snamo.ready", timeout=15_000)

    def js(self, expr: str) -> Any:
        return self.page.evaluate(expr)

    def drawn(self) -> dict[str, Any]:
        return self.js("window.snamo.drawn")

    def pixels(self) -> str:
        return self.js("document.getElementById('map').toDataURL()")

    def pixel(self, x: float, y: float) -> tuple[int, int, int]:
        rgba = self.js(
            f"Array.from(document.getElementById('map').getContext('2d')"
            f".getImageData({round(x)}, {round(y)}, 1, 1).data)"
        )
        return tuple(rgba[:3])


@pytest.fixture()
def page(browser: Any, run_dir: Path) -> Any:
    p = Page(browser, run_dir / "run.html")
    yield p
    p.page.close()


def test_loads_with_no_console_error(page: Page, run_dir: Path) -> None:
    assert page.errors == []
    assert page.js("document.getElementById('error').textContent") == ""
    steps = [r for r in read_jsonl(run_dir / "out" / "trace.jsonl") if r["type"] == "step"]
    assert page.js("document.getElementById('slider').max") == str(len(steps) - 1)
    assert "two-rooms" in page.page.title()


def test_slider_moves_the_robot_to_the_trace_pose(page: Page, run_dir: Path) -> None:
    steps = [r for r in read_jsonl(run_dir / "out" / "trace.jsonl") if r["type"] == "step"]
    fill = hex_to_rgb(PALETTE.robot)
    seen = set()
    for k in (0, 57, 131, len(steps) - 1):
        page.page.locator("#slider").fill(str(k))  # as a user drags it: an input event
        d = page.drawn()
        assert d["frame"] == k and d["step"] == steps[k]["index"]
        x, y, yaw = d["robots"][0]
        assert [x, y, yaw] == pytest.approx(steps[k]["pose"], abs=1e-3)
        # and the disc is painted there: a point inside it, beside the heading tick
        sx, sy = page.js(f"window.snamo.toScreen({x}, {y})")
        import math

        r = page.js("window.snamo.data.robots[0].radius") * page.js(
            "window.snamo.toScreen(1, 0)[0] - window.snamo.toScreen(0, 0)[0]"
        )
        px = sx + 0.5 * r * math.cos(-yaw + math.pi / 2)
        py = sy + 0.5 * r * math.sin(-yaw + math.pi / 2)
        assert page.pixel(px, py) == pytest.approx(fill, abs=2)
        seen.add((round(sx), round(sy)))
    assert len(seen) == 4  # the robot moved on the canvas
    assert page.errors == []


def test_play_advances_the_timeline(page: Page) -> None:
    page.page.select_option("#speed", "16")
    page.page.click("#play")
    page.page.wait_for_function("window.snamo.frame() > 20", timeout=10_000)
    page.page.click("#play")  # pause
    f = page.js("window.snamo.frame()")
    page.page.wait_for_timeout(300)
    assert page.js("window.snamo.frame()") == f


def test_toggles_change_what_is_drawn(page: Page) -> None:
    page.page.locator("#slider").fill("60")
    base, d = page.pixels(), page.drawn()
    assert not d["social"] and d["mode"] == "k0" and d["plans"] and d["taboo"] == 3
    page.page.check("#show-social")
    assert page.drawn()["social"] and page.pixels() != base
    page.page.uncheck("#show-social")
    assert page.pixels() == base
    page.page.uncheck("#show-plans")
    assert page.drawn()["plans"] == [] and page.pixels() != base
    page.page.check("#show-plans")
    page.page.uncheck("#show-taboo")
    assert page.drawn()["taboo"] == 0 and page.pixels() != base
    page.page.check("#show-taboo")
    # knowledge against the truth: at step 60 the robot has not seen the second box
    known = page.drawn()["obstacles"]
    page.page.select_option("#view", "truth")
    d = page.drawn()
    assert d["mode"] == "truth" and page.pixels() != base
    assert set(d["obstacles"]) > set(known) and d["unseen"] == 0
    page.page.select_option("#view", "k0")
    assert page.pixels() == base
    page.page.uncheck("#show-sensors")
    assert page.drawn()["sensors"] == 0 and page.pixels() != base
    assert page.errors == []


def test_table_matches_the_report(page: Page, run_dir: Path) -> None:
    report = json.loads((run_dir / "out" / "report.json").read_text())
    rows = page.js(
        "Array.from(document.querySelectorAll('table.goals tr')).map("
        "r => Array.from(r.cells).map(c => c.textContent))"
    )
    head, *body = rows
    assert head == [
        "goal",
        "reached",
        "transit",
        "push",
        "pushes",
        "taboo",
        "obs",
        "replans",
        "plan s",
        "steps",
    ]

    def cells(g: dict[str, Any]) -> list[str]:
        return [
            f"{g['transit_length']:.2f}",
            f"{g['push_length']:.2f}",
            str(g["pushes"]),
            str(g["taboo_intrusions"]),
            str(g["observations"]),
            str(g["replans"]),
            f"{g['planning_time_s']:.3f}",
            str(g["steps"]),
        ]

    goals = report["goals"]
    assert len(body) == len(goals) + 1
    for row, g in zip(body, goals, strict=False):
        assert row == [str(g["index"] + 1), "yes" if g["reached"] else "no", *cells(g)]
    t = report["totals"]
    assert body[-1] == ["all", f"{t['reached']}/{t['goals']}", *cells(t)]


def test_multi_robot_colours(browser: Any, tmp_path: Path) -> None:
    res = runner.invoke(
        app,
        [
            "run",
            "-q",
            str(ROOT / "examples" / "corridor_swap.yaml"),
            "-o",
            str(tmp_path / "o"),
            "--html",
            str(tmp_path / "m.html"),
        ],
    )
    assert res.exit_code == 0, res.output
    p = Page(browser, tmp_path / "m.html")
    try:
        assert p.errors == []
        d = p.drawn()
        assert len(d["robots"]) == 2 and len(d["plans"]) + 0 >= 0
        for i, (x, y, _) in enumerate(d["robots"]):
            sx, sy = p.js(f"window.snamo.toScreen({x}, {y - 0.05})")
            assert p.pixel(sx, sy) == pytest.approx(hex_to_rgb(PALETTE.robot_fill(i)), abs=2)
        assert len(p.js("Array.from(document.querySelectorAll('table.goals'))")) == 2
        opts = p.js("Array.from(document.querySelectorAll('#view option')).map(o => o.value)")
        assert opts == ["k0", "k1", "kall", "truth"]
    finally:
        p.page.close()


def test_people_are_drawn(browser: Any, tmp_path: Path) -> None:
    """A scenario with people: each person is drawn at the trace's place, in their
    colour, with their personal space; the toggle hides them."""
    res = runner.invoke(
        app,
        ["run", "-q", str(ROOT / "examples" / "people.yaml"), "-o", str(tmp_path / "o"),
         "--html", str(tmp_path / "p.html")],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    steps = [r for r in read_jsonl(tmp_path / "o" / "trace.jsonl") if r["type"] == "step"]
    p = Page(browser, tmp_path / "p.html")
    try:
        assert p.errors == []
        d = p.drawn()
        assert [i for i, _, _ in d["people"]] == ["h1", "h2", "h3"]
        first = {h["id"]: h["xy"] for h in steps[0]["humans"]}
        for pid, x, y in d["people"]:
            assert (x, y) == pytest.approx(first[pid], abs=1e-3)
        _, x, y = d["people"][2]  # h3 stands: sample beside the id text, inside the disc
        sx, sy = p.js(f"window.snamo.toScreen({x}, {y - 0.12})")
        assert p.pixel(sx, sy) == pytest.approx(hex_to_rgb(PALETTE.person), abs=2)
        p.js("document.getElementById('show-people').click()")
        assert p.drawn()["people"] == []
    finally:
        p.page.close()
