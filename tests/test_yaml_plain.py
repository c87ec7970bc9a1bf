"""The plain YAML path (events straight to data) gives exactly what the node-tree path gives.

``load_yaml`` builds a plain document (no anchor, alias, tag, merge key or complex key:
every scenario file) from libyaml's events without composing nodes, and sends every
other document to ``load_yaml_full``, the composer with paths and limits. The two must
agree on everything: the data, the line of every field, the quoted fields, the duplicate
keys, and the problem a refused document gets. Checked on every YAML file the project
ships or tests, on the hostile mutants of the fuzz corpus and on random documents; the
data is also checked against PyYAML's own safe loader (with YAML 1.2 floats), which
shares no code with the plain path.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import example, given, settings
from hypothesis import strategies as st

from fuzz_corpus import mutants
from snamo.errors import ScenarioError
from snamo.scenario.limits import MAX_YAML_NODES
from snamo.scenario.write import scenario_to_yaml
from snamo.scenario.yamlpos import SnamoYamlLoader, load_yaml, load_yaml_full
from snamo.worldgen.generator import generate_world

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted(
    p
    for pattern in ("examples/*.yaml", "src/snamo/data/*.yaml", "tests/data/**/*.yaml")
    for p in ROOT.glob(pattern)
)


class _Yaml12Loader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2 floats: an independent reading of the data."""


_Yaml12Loader.yaml_implicit_resolvers = {
    k: [(t, rx) for t, rx in v if t != "tag:yaml.org,2002:float"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"^(?:[-+]?(?:(?:\.[0-9]+|[0-9]+\.[0-9]*)(?:[eE][-+]?[0-9]+)?|[0-9]+[eE][-+]?[0-9]+)"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
    ),
    list("-+0123456789."),
)


def _outcome(load: Any, text: str) -> tuple[Any, ...]:
    """What a loader gives, comparable: repr of the data (NaN, -0.0 and key order
    count), the line map, the quoted paths and the problems; or the refusal."""
    try:
        data, lines, problems = load(text, "<t>")
    except ScenarioError as e:
        return ("refused", [(p.path, p.message, p.line) for p in e.problems])
    return ("ok", repr(data), sorted(lines.items()), sorted(lines.quoted), problems)


def _is_plain(text: str) -> bool:
    """The plain path took the document (it did not hand it to the full path)."""
    loader = SnamoYamlLoader(text)
    try:
        loader.build_plain()
    except Exception:
        return False
    finally:
        loader.dispose()
    return True


def _same(text: str) -> None:
    assert _outcome(load_yaml, text) == _outcome(load_yaml_full, text)


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_shipped_files_take_the_plain_path_and_agree(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert _is_plain(text), f"{path} is a plain document: the fast path must take it"
    _same(text)
    data, _, _ = load_yaml(text, str(path))
    assert repr(data) == repr(yaml.load(text, Loader=_Yaml12Loader))


def test_there_are_files_to_check() -> None:
    assert len(FILES) >= 8


@pytest.mark.parametrize(("rooms", "obstacles", "robots"), [(2, 6, 1), (4, 20, 3)])
def test_written_scenarios_take_the_plain_path(rooms: int, obstacles: int, robots: int) -> None:
    """What ``snamo generate`` and ``save_scenario`` write is plain, and reads back the same."""
    world = generate_world(rooms, obstacles, (10.0, 8.0), seed=3, robots=robots)
    text = scenario_to_yaml(world)
    assert _is_plain(text)
    _same(text)


def test_fuzz_mutants_agree() -> None:
    checked = 0
    for m in mutants(seed=7, count=48):
        text = m.files.get(m.entry)
        if text is None or not m.entry.endswith(".yaml"):
            continue
        _same(text.decode("utf-8", errors="replace"))
        checked += 1
    assert checked >= 20


def test_too_many_values_refused_with_the_prescans_words() -> None:
    text = "world:\n  obstacles: [" + ", ".join(["1"] * (MAX_YAML_NODES + 5)) + "]\n"
    plain, full = _outcome(load_yaml, text), _outcome(load_yaml_full, text)
    assert plain == full
    assert plain[0] == "refused" and "more than" in plain[1][0][1]


TRICKY = [
    "yes", "No", "on", "~", "null", "", "1e3", "1E3", ".5", "5.", "-0.5e-3", "+1.0", "-0",
    "0", "012", "0x1F", "0b11", "1_000", "1:30", ".inf", "-.inf", ".nan", "2001-12-14",
    "2001-13-45", "<<", "=", "a b", "'q'", '"d"', "#c", "- x", "a: b", "&a", "*a", "!!str 1",
    "9" * 30, "-1.5", "3.25", "x" * 45,
]  # fmt: skip
scalars = st.one_of(
    st.sampled_from(TRICKY),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.booleans(),
    st.none(),
)
keys = st.one_of(st.sampled_from(TRICKY[:30]), st.text(min_size=1, max_size=4), st.integers(-9, 9))
trees = st.recursive(
    scalars,
    lambda kids: st.one_of(st.lists(kids, max_size=4), st.dictionaries(keys, kids, max_size=4)),
    max_leaves=20,
)


@settings(max_examples=150, deadline=None)
@given(trees, st.sampled_from([None, True, False]), st.sampled_from([None, '"', "'"]))
def test_random_documents_agree(tree: Any, flow: bool | None, style: str | None) -> None:
    text = yaml.safe_dump(tree, default_flow_style=flow, default_style=style, width=30)
    _same(text)


FRAGMENTS = [
    "a: 1\n", "b:\n", "  - 2\n", "  - [3, 4]\n", "c: &x {d: 5}\n", "e: *x\n", "f:\n  <<: *x\n",
    "g: !!str 7\n", "? [h]\n: 8\n", "---\n", "...\n", "%YAML 1.1\n---\n", "i: 'j'\n",
    'k: "l\\n"\n', "a: 9\n", "m: {n: [o, {p: q}]}\n", "\tr: s\n", "t: [u\n", "v: 2001-01-01\n",
    "w: .NaN\n", "x: -0.0\n", "y: 1.50\n", "z:   - bad\n", "- top\n", "plain text\n",
]  # fmt: skip


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(FRAGMENTS), min_size=1, max_size=8))
@example(["a: 1\n", "a: 9\n"])  # a duplicate key
@example(["c: &x {d: 5}\n", "e: *x\n"])  # an alias: the full path
@example(["y: 1.50\n", "x: -0.0\n", "w: .NaN\n"])
def test_random_texts_agree(parts: list[str]) -> None:
    _same("".join(parts))


@pytest.mark.parametrize(
    ("text", "plain"),
    [
        ("a: 1\nb: [1.5, -2, x]\n", True),
        ("a: &k 1\nb: *k\n", False),
        ("a: !!float 1\n", False),
        ("a: 2001-01-01\n", False),  # a timestamp: the full path decides
        ("<<: {a: 1}\n", False),
        ("? [a]\n: 1\n", False),
        ("a: 1\n---\nb: 2\n", False),
        ("a: " + "9" * 5000 + "\n", False),  # past int()'s digit limit: the full path refuses
    ],
)
def test_which_documents_are_plain(text: str, plain: bool) -> None:
    assert _is_plain(text) is plain
    _same(text)


def test_numbers_read_as_the_constructor_reads_them() -> None:
    data, _, _ = load_yaml("[0.5, -0.0, 12, -0, 3.000, 1.5e3, 012, +1]\n", "<t>")
    assert repr(data) == repr([0.5, -0.0, 12, 0, 3.0, 1500.0, 10, 1])
    assert math.copysign(1.0, data[1]) == -1.0
