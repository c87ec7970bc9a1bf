"""Mutation fuzzing of scenario files: a valid scenario or a :class:`ScenarioError`, nothing else.

Hypothesis mutates the example scenarios, the embedded default, the namosim SVGs and
the 2019 worlds (the copies in tests/data/, so that every machine fuzzes the same
corpus) with the
failure classes of hostile files: extreme numbers, deep nesting, alias bombs and
self-referencing aliases, huge strings, scaled transforms and arcs, nested groups,
cut and repeated lines. Every load must end in a scenario or a ``ScenarioError`` (exit
2 in the CLI) naming the file, with no warning, and its work is bounded in counts, not
seconds: YAML parser events, flattened SVG points, grid cells of a valid scenario.

Derandomized and quick in the suite; ``SNAMO_FUZZ_EXAMPLES=5000`` runs a campaign.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import snamo.importers.svg as svg
from fuzz_corpus import mutants
from snamo.cli.validate_cmd import summary_rows
from snamo.errors import ScenarioError
from snamo.grid.frame import MAX_CELLS, GridFrame
from snamo.importers import import_file, load_scenario
from snamo.scenario.limits import MAX_SVG_POINTS, MAX_YAML_NODES
from snamo.scenario.yamlpos import SnamoYamlLoader

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
CORPUS = sorted(
    [
        *ROOT.glob("examples/*.yaml"),
        *ROOT.glob("src/snamo/data/*.yaml"),
        *DATA.glob("namosim/*.svg"),
        *DATA.glob("snamo-sim-2019/*.yaml"),
    ]
)
TEXTS = {p: p.read_text(encoding="utf-8") for p in CORPUS}
EXAMPLES = int(os.environ.get("SNAMO_FUZZ_EXAMPLES", "200"))
CAMPAIGN = "SNAMO_FUZZ_EXAMPLES" in os.environ  # random inputs; the suite's run is derandomized

#: Parser events one load may consume: the composer stops after MAX_YAML_NODES nodes.
MAX_EVENTS = 2 * MAX_YAML_NODES + 8

HOSTILE_NUMBERS = ["1e300", "1e308", "-1e308", "1e400", "5e-324", ".inf", "-.inf", ".nan",
                   "nan", "inf", "0", "-0.0", "0.5e0", "1_000", "0x1F", "9" * 400, "1e-9",
                   "'0.5'", "1e6", "-1e6", "1000001"]  # fmt: skip
SVG_NUMBERS = ["1e300", "1e308", "-1e308", "1e400", "5e-324", "0", "nan", "inf", "1e200",
               "-1e-300", "9" * 400]  # fmt: skip
NUMBER = r"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])"
YAML_SNIPPETS = [
    "[" * 200 + "]" * 200,
    "{a: " * 100 + "1" + "}" * 100,
    "&a [*a]",
    "&m {<<: *m}",
    "x" * 20_000,
    "!!python/object:os.system 1",
    "2001-13-45",
    "!!binary '!!!'",
    "!!bool maybe",
    "[1e300, 1e300]",
    "[[0, 0], [1e308, 0], [1e308, 1e308]]",
    "{id: x, class: box, polygon: [[0, 0], [1, 0]]}",
]
BOMB = "\n".join(
    [f"b0: &b0 [{', '.join(['1'] * 10)}]"]
    + [f"b{i}: &b{i} [{', '.join([f'*b{i - 1}'] * 10)}]" for i in range(1, 9)]
)
SVG_SNIPPETS = [
    '<g transform="scale(1e200)"><path type="wall" d="M1,1 h1 v1 z"/></g>',
    '<path type="wall" d="M100,100 A1e300,1e300 0 0 1 200,100 Z"/>',
    '<path type="movable" d="M0,0 ' + "C1e9,1e9 -1e9,1e9 0,0 " * 300 + 'z"/>',
    "<g>" * 2000 + '<path type="wall" d="M1,1 h1 v1 z"/>' + "</g>" * 2000,
    '<g transform="rotate(1e300) skewX(90)"><rect type="wall" width="1" height="1"/></g>',
    '<circle type="movable" cx="1" cy="1" r="1e300"/>',
    '<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]>',
]


@st.composite
def mutated(draw: st.DrawFn) -> tuple[str, str]:
    """(suffix, text): a corpus file with one to three mutations."""
    import re

    path = draw(st.sampled_from(CORPUS))
    text = TEXTS[path]
    is_svg = path.suffix == ".svg"
    for _ in range(draw(st.integers(1, 3))):
        lines = text.splitlines()
        kind = draw(st.sampled_from(["number", "snippet", "lines", "cut", "bytes"]))
        if kind == "number":
            spots = [m.span() for m in re.finditer(NUMBER, text)]
            if spots:
                a, b = draw(st.sampled_from(spots))
                pool = SVG_NUMBERS if is_svg else HOSTILE_NUMBERS
                text = text[:a] + draw(st.sampled_from(pool)) + text[b:]
        elif kind == "snippet" and is_svg:
            at = text.rfind("</")  # the root's end tag (svg or svg:svg)
            snippet = draw(st.sampled_from(SVG_SNIPPETS))
            if snippet.startswith("<!DOCTYPE"):
                text = snippet + text.split("?>", 1)[-1]
            elif at >= 0:
                text = text[:at] + snippet + text[at:]
        elif kind == "snippet":
            spots = [m.end() for m in re.finditer(r":[ ]", text)]
            if spots and draw(st.booleans()):
                at = draw(st.sampled_from(spots))
                end = text.find("\n", at)
                end = len(text) if end < 0 else end
                text = text[:at] + draw(st.sampled_from(YAML_SNIPPETS)) + text[end:]
            else:
                text = BOMB + "\n" + text
        elif kind == "lines" and lines:
            i = draw(st.integers(0, len(lines) - 1))
            reps = draw(st.sampled_from([0, 2, 50]))
            lines[i : i + 1] = [lines[i]] * reps
            text = "\n".join(lines) + "\n"
        elif kind == "cut":
            text = text[: draw(st.integers(0, len(text)))]
        else:
            at = draw(st.integers(0, len(text)))
            text = text[:at] + draw(st.text(max_size=8)) + text[at:]
    return path.suffix, text


def check_one(suffix: str, text: str) -> None:
    """Load ``text`` as a file: a valid scenario or a ScenarioError naming it, bounded work."""
    events = [0]
    points = [0]
    get_event = SnamoYamlLoader.get_event
    segment_points = svg._segment_points

    def counting_event(self: SnamoYamlLoader):  # type: ignore[no-untyped-def]
        events[0] += 1
        return get_event(self)

    def counting_points(seg, tol):  # type: ignore[no-untyped-def]
        out = segment_points(seg, tol)
        points[0] += len(out)
        return out

    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / f"fuzzed{suffix}"
        f.write_text(text, encoding="utf-8", errors="surrogatepass")
        with (
            mock.patch.object(SnamoYamlLoader, "get_event", counting_event),
            mock.patch.object(svg, "_segment_points", counting_points),
            warnings.catch_warnings(),
        ):
            warnings.simplefilter("error")  # e.g. shapely's overflow RuntimeWarnings
            for load in (load_scenario, lambda p: import_file(p, goals=[(0.0, 0.0, 0.0)])):
                try:
                    s = load(f)
                except ScenarioError as e:
                    assert e.problems and e.source == str(f), e
                    continue
                scenario = getattr(s, "scenario", s)
                cells = GridFrame.cells_for(scenario.world.bounds, scenario.resolution)
                assert cells <= MAX_CELLS
                assert summary_rows(scenario)  # what `snamo validate` prints of it
    # the work, in counts: each load parses its file at most twice (detection, import)
    assert events[0] <= 4 * MAX_EVENTS, events
    assert points[0] <= 2 * MAX_SVG_POINTS + 2 * 4096, points


@settings(
    max_examples=EXAMPLES,
    derandomize=not CAMPAIGN,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(mutated())
@example((".yaml", BOMB + "\n" + TEXTS[CORPUS[0]]))
@example((".yaml", "a: &a [*a]\n"))
@example((".yaml", ""))  # an empty file given goals: once an error with no problem
@example((".svg", '<svg><path type="wall" d="M1e308,1 c0,-3 3,-7 7,-7"/></svg>'))  # numpy overflow
@example((".svg", '<svg><path type="wall" d="M0,0 C1e308,0 -1e308,0 1,1"/></svg>'))
@example((".svg", '<?xml version="1.0" encoding="UTF-1e300"?><svg/>'))  # LookupError
@example((".yaml", "[" * 5000 + "]" * 5000))
@example((".yaml", "format: snamo/1\nname: " + "x" * 100_000 + "\n"))
@example((".svg", "<svg>" + "<g>" * 3000 + "</g>" * 3000 + "</svg>"))
def test_mutated_files_are_valid_or_refused(case: tuple[str, str]) -> None:
    check_one(*case)


HOSTILE_CLI = {
    "alias_bomb.yaml": (BOMB + "\nformat: snamo/1\n", "alias bomb"),
    "tiny_resolution.yaml": (
        TEXTS[ROOT / "examples" / "two_rooms.yaml"].replace("resolution: 0.1", "resolution: 4e-9"),
        "resolution must be at least 0.0001 m",
    ),
    "deep.yaml": ("[" * 100 + "]" * 100 + "\n", "nested deeper than"),
    "scaled.svg": (
        (lambda t: t[: t.rfind("</")] + SVG_SNIPPETS[0] + t[t.rfind("</") :])(
            TEXTS[DATA / "namosim" / "minimal_nav_only.svg"]
        ),
        "beyond the",
    ),
}


@pytest.mark.parametrize("name", list(HOSTILE_CLI))
def test_snamo_validate_refuses_hostile_files_with_exit_2(tmp_path: Path, name: str) -> None:
    text, fragment = HOSTILE_CLI[name]
    f = tmp_path / name
    f.write_text(text)
    r = subprocess.run(
        [str(Path(sys.executable).parent / "snamo"), "validate", str(f)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert r.returncode == 2, r.stderr
    err = " ".join(r.stderr.split())
    assert str(f) in r.stderr, err
    assert fragment in err and "internal error" not in err and "Traceback" not in err, err


# --------------------------------------------------------------------------- the CLI on mutants

#: Seed-0 mutants of tests/fuzz_corpus.py (benchmarks/fuzz_cli.py runs hundreds).
CLI_MUTANTS = list(mutants(0, 24))


def _validate_in_process(entry: Path) -> tuple[int, str]:
    """``snamo validate ENTRY`` through typer's runner, guarded against a hang (a FIFO)."""
    import threading

    from typer.testing import CliRunner

    from snamo.cli.main import app

    out: list[tuple[int, str]] = []

    def go() -> None:
        r = CliRunner().invoke(app, ["validate", str(entry)])  # no COLUMNS: rich's console
        # is made once per process, and later tests expect its 80 columns
        out.append((r.exit_code, r.stderr + (f"{r.exception!r}" if r.exit_code == 1 else "")))

    t = threading.Thread(target=go, daemon=True)
    t.start()
    t.join(120)
    assert out, f"snamo validate {entry} hung"
    return out[0]


def test_snamo_validate_on_mutants_exits_0_or_2(tmp_path: Path) -> None:
    codes = []
    for m in CLI_MUTANTS:
        entry = m.write(tmp_path / m.name)
        code, err = _validate_in_process(entry)
        codes.append(code)
        assert code in (0, 2), f"{m.name} ({m.what}): exit {code}: {err}"
        assert "Traceback" not in err and "internal error" not in err, (m.name, err)
        if code == 2:  # (long paths are folded at 80 columns)
            assert err.startswith("error: ") and m.entry in err.replace("\n", ""), (m.name, err)
    assert 0 in codes and 2 in codes  # the corpus has both valid and refused mutants


@pytest.mark.parametrize("kind", ["map-", "text-"])
def test_snamo_run_on_a_valid_mutant_ends_cleanly(tmp_path: Path, kind: str) -> None:
    # in a subprocess: a kernel writing out of bounds would be a signal, not an exit code
    from fuzz_corpus import run_cli

    for m in mutants(0, 60):
        if not m.name.startswith(kind):
            continue
        entry = m.write(tmp_path / m.name)
        if _validate_in_process(entry)[0] != 0:
            continue
        o = run_cli(["run", str(entry), "-q", "--no-trace", "-o", "out"], entry.parent, 300)
        assert not o.problems(), (m.name, m.what, o.problems(), o.stderr[-2000:])
        return
    pytest.fail(f"no valid {kind} mutant among the first 60")
