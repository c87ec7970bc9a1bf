"""Docs that cannot drift: every ``snamo ...`` command shown in README.md and docs/*.md
parses with the current command line (click's parser on the typer app, nothing run), and
the README's benchmark figures are the ones ``benchmarks/figures.py`` writes from
docs/benchmarks.json.

Commands are taken from code blocks (lines that run ``snamo``, also after ``&&``) and
from inline code spans that start with ``snamo``. Synopses are read as a user would:
``[...]`` is optional (kept), ``a|b`` takes the first choice, ``NAME...`` one name, and an
all-capitals placeholder given to a number option stands for a number. A span that ends
with an option needing a value (``snamo compare --png``) names the option: it must
exist. A line or span followed by ``<!-- illustrative -->`` is not checked.
"""

from __future__ import annotations

import itertools
import json
import re
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import click
import pytest
import typer

from snamo.cli.main import app

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
ILLUSTRATIVE = "<!-- illustrative -->"
FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.M | re.S)
SPAN = re.compile(r"`(snamo [^`]+)`(\s*" + re.escape(ILLUSTRATIVE) + ")?")
PLACEHOLDER = re.compile(r"^[A-Z][A-Z0-9_]*$")


def _usage_errors() -> tuple[type[Exception], ...]:
    """click's UsageError, and that of the click that typer >= 0.20 vendors."""
    errors: list[type[Exception]] = [click.UsageError]
    try:
        from typer._click.exceptions import UsageError
    except ImportError:
        pass
    else:
        errors.append(UsageError)
    return tuple(errors)


USAGE_ERRORS = _usage_errors()


@dataclass(frozen=True)
class Shown:
    """A command as a document shows it."""

    doc: str
    line: int
    text: str
    inline: bool


def _commands_in_block(body: str) -> list[str]:
    out = []
    joined = body.replace("\\\n", " ")
    for line in joined.splitlines():
        if ILLUSTRATIVE in line:
            continue
        for part in re.split(r"&&|;|\|\|", line):
            words = part.strip().removeprefix("$ ").strip()
            m = re.match(r"^(?:\S*/)?snamo(\s.*|)$", words)
            if m:
                out.append("snamo" + m.group(1))
    return out


def shown_commands() -> list[Shown]:
    found: list[Shown] = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        name = doc.relative_to(ROOT).as_posix()
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 2
            for cmd in _commands_in_block(m.group(1)):
                found.append(Shown(name, line, cmd, inline=False))
        prose = FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), text)
        flat = prose.replace("\n", " ")
        for m in SPAN.finditer(flat):
            if m.group(2):
                continue
            line = prose.count("\n", 0, m.start()) + 1
            found.append(Shown(name, line, m.group(1), inline=True))
    return found


FLAG_SPAN = re.compile(r"`(--[a-z][\w/-]*)[^`]*`")
HEADING = re.compile(r"^#+ ", re.M)


@dataclass(frozen=True)
class Flag:
    """An option named in prose: it must exist on ``commands`` (all of them when the
    flag is in a table row of one command; at least one, for a section's commands)."""

    doc: str
    line: int
    flag: str
    commands: tuple[str, ...]
    every: bool


def _command_name(span: str) -> str:
    """The command a span names ("" for none, e.g. ``snamo --help``)."""
    args = synopsis_args(span)
    return args[0] if args and not args[0].startswith("-") else ""


def documented_flags() -> list[Flag]:
    found: list[Flag] = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        name = doc.relative_to(ROOT).as_posix()
        prose = FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), text)
        starts = [0, *(m.start() for m in HEADING.finditer(prose)), len(prose)]
        for a, b in itertools.pairwise(starts):
            section = prose[a:b]
            spans = SPAN.finditer(section.replace("\n", " "))
            cmds = tuple(dict.fromkeys(n for m in spans if (n := _command_name(m.group(1)))))
            for k, row in enumerate(section.splitlines()):
                line = prose.count("\n", 0, a) + k + 1
                cells = row.split(" | ") if row.startswith("|") else []
                first = SPAN.search(cells[0]) if cells else None
                rest = " | ".join(cells[1:]) if first else SPAN.sub("", row)
                for m in FLAG_SPAN.finditer(rest):
                    for flag in m.group(1).split("/"):
                        if first:
                            found.append(
                                Flag(name, line, flag, (_command_name(first.group(1)),), True)
                            )
                        elif cmds:
                            found.append(Flag(name, line, flag, cmds, False))
    return found


def synopsis_args(text: str) -> list[str]:
    """The argument list a synopsis stands for (see the module docstring)."""
    text = text.replace("\\|", "|").replace("[", " ").replace("]", " ")
    words = shlex.split(text, comments=True)[1:]  # drop "snamo"
    out = []
    for w in words:
        if "|" in w and not w.startswith("-"):
            w = w.split("|")[0]
        out.append(w.removesuffix("..."))
    return out


# The click classes are those of typer's click (vendored from typer 0.20 on): duck typing.
Command = Any


def _option(cmd: Command, token: str) -> Any:
    flag = token.split("=", 1)[0]
    ctx = cmd.make_context(cmd.name or "snamo", [], resilient_parsing=True)
    if flag in cmd.get_help_option_names(ctx):
        return flag  # every command has its help option
    for p in cmd.params:
        if p.param_type_name == "option" and flag in (*p.opts, *p.secondary_opts):
            return p
    return None


def _number_kind(opt: Any) -> type | None:
    """``int`` or ``float`` for a number option, else None (click's or typer's types)."""
    name = getattr(getattr(opt, "type", None), "name", None)
    if name in ("integer", "float"):
        return int if name == "integer" else float
    ann = getattr(getattr(opt, "type_descriptor", None), "annotation", None)
    return ann if ann in (int, float) else None


def _with_numbers(cmd: Command, args: list[str]) -> list[str]:
    """Placeholders given to int/float options replaced by a number."""
    out = list(args)
    for i in range(len(out) - 1):
        opt = _option(cmd, out[i]) if out[i].startswith("-") else None
        if opt is not None and not opt.is_flag and PLACEHOLDER.match(out[i + 1]):
            kind = _number_kind(opt)
            if kind is not None:
                out[i + 1] = "1" if kind is int else "1.0"
    return out


def check(shown: Shown) -> None:
    """Parse ``shown`` with the app (raise click's error if it does not parse)."""
    root = typer.main.get_command(app)
    args = synopsis_args(shown.text)
    cmd: Command = root
    ctx = root.make_context("snamo", list(args), resilient_parsing=True)
    names: list[str] = []
    rest = list(args)
    while hasattr(cmd, "resolve_command"):  # a group
        # group options first (none of the documented commands uses any but --version)
        while rest and rest[0].startswith("-"):
            assert _option(cmd, rest[0]) is not None, f"{rest[0]}: no such option of snamo"
            rest = rest[1:]
        if not rest:
            return  # e.g. "snamo --version"
        first = rest[0]
        name, sub, rest = cmd.resolve_command(ctx, rest)
        assert sub is not None and name is not None, f"snamo has no command {first!r}"
        names.append(name)
        cmd, ctx = sub, type(ctx)(sub, info_name=name, parent=ctx)
    for tok in rest:  # every flag used exists (the --help-level check)
        if tok.startswith("-") and tok != "-" and not re.match(r"^-\d", tok):
            if tok in ("--help", "-h"):
                continue
            assert _option(cmd, tok) is not None, f"snamo {' '.join(names)}: no option {tok}"
    if shown.inline and not rest:
        return  # "`snamo convert`" names the command
    last = _option(cmd, rest[-1]) if rest and rest[-1].startswith("-") else None
    if shown.inline and last is not None and not last.is_flag:
        rest = rest[:-1]  # "snamo compare --png" names the option
    cmd.make_context(" ".join(["snamo", *names]), _with_numbers(cmd, rest), parent=ctx.parent)


COMMANDS = shown_commands()


def test_the_docs_show_commands() -> None:
    docs = {s.doc for s in COMMANDS}
    assert {"README.md", "docs/outputs.md", "docs/format.md"} <= docs
    assert len(COMMANDS) > 20


@pytest.mark.parametrize("shown", COMMANDS, ids=[f"{s.doc}:{s.line}" for s in COMMANDS])
def test_documented_command_parses(shown: Shown) -> None:
    try:
        check(shown)
    except USAGE_ERRORS as e:  # NoSuchOption, BadParameter, MissingParameter, ...
        pytest.fail(
            f"{shown.doc}:{shown.line}: `{shown.text}` does not parse: {e.format_message()}"
        )


FLAGS = documented_flags()


def test_options_named_in_prose_exist() -> None:
    root = typer.main.get_command(app)
    ctx = root.make_context("snamo", [], resilient_parsing=True)
    assert any(f.every for f in FLAGS) and any(not f.every for f in FLAGS)
    wrong = []
    for f in FLAGS:
        have = [c for c in f.commands if _option(root.get_command(ctx, c), f.flag) is not None]
        if (len(have) < len(f.commands)) if f.every else not have:
            wrong.append(f"{f.doc}:{f.line}: {f.flag} is not an option of {' / '.join(f.commands)}")
    assert wrong == []


@pytest.mark.parametrize(
    "text",
    [
        "snamo run --no-such-flag",
        "snamo frobnicate",
        "snamo run --seed many",
        "snamo validate --planners namo",
    ],
)
def test_a_wrong_command_is_caught(text: str) -> None:
    with pytest.raises((*USAGE_ERRORS, AssertionError)):
        check(Shown("x.md", 1, text, inline=False))


def test_synopsis_reading() -> None:
    assert synopsis_args("snamo run [FILE] [-p navigation\\|namo\\|snamo] [--seed N]") == [
        "run", "FILE", "-p", "navigation", "--seed", "N",
    ]  # fmt: skip
    assert synopsis_args("snamo batch SCENARIOS... --seeds 0-4") == [
        "batch", "SCENARIOS", "--seeds", "0-4",
    ]  # fmt: skip


# --------------------------------------------------------------------------- figures

sys.path.insert(0, str(ROOT / "benchmarks"))
import figures  # noqa: E402


def test_readme_figures_are_the_generated_ones() -> None:
    data = json.loads((ROOT / "docs" / "benchmarks.json").read_text(encoding="utf-8"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert figures.update(readme, data) == readme, "run: python benchmarks/figures.py"


def test_readme_figures_agree_with_the_benchmark_report() -> None:
    """Every number of the README's block is in docs/benchmarks.md (same JSON, same run)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    a, b = figures.block_span(readme)
    report = (ROOT / "docs" / "benchmarks.md").read_text(encoding="utf-8")
    numbers = set(re.findall(r"(?<![\w.])\d+(?:\.\d+)?(?![\w.]*\d)", readme[a:b]))
    assert numbers and sorted(n for n in numbers if n not in report) == []


def test_figures_follow_the_json() -> None:
    data = json.loads((ROOT / "docs" / "benchmarks.json").read_text(encoding="utf-8"))
    data["batch"]["2"] = data["batch"]["1"] / 1.5
    data["study"]["snamo:max_moves=2"] = dict(
        data["study"]["snamo"], reached=data["study"]["snamo"]["reached"] + 3, success_rate=0.5
    )
    text = figures.render(data)
    assert "1.50x faster on 2 workers" in text
    assert "`snamo:max_moves=2`" in text and "50.00 %" in text and "+3 on one-move" in text
    # the sentence on S-NAMO's intrusions says what the study measured
    sn = data["study"]["snamo"]
    sn.update(goals_ending_with_intrusion=3, intrusion_stops={"push blocked": 2, "failed push": 1})
    text = figures.render(data)
    assert "S-NAMO's 3 goals with an intrusion" in text and "2 push blocked, 1 failed push" in text
    sn.update(goals_ending_with_intrusion=0, intrusion_stops={})
    text = figures.render(data)
    assert "No goal of S-NAMO ends with a moved box" in text and "stopped halfway" not in text
    data["quick"] = True
    with pytest.raises(figures.FiguresError, match="quick mode"):
        figures.render(data)


def test_figures_script_check_mode(tmp_path: Path) -> None:
    readme = tmp_path / "README.md"
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    a, b = figures.block_span(text)
    readme.write_text(text[:a] + "stale 82.75 %\n" + text[b:], encoding="utf-8")
    js = str(ROOT / "docs" / "benchmarks.json")
    assert figures.main(["--check", "--readme", str(readme), "--json", js]) == 1
    assert figures.main(["--readme", str(readme), "--json", js]) == 0
    assert readme.read_text(encoding="utf-8") == text
    readme.write_text("no block here\n", encoding="utf-8")
    assert figures.main(["--readme", str(readme), "--json", js]) == 2


def test_many_moves_section_states_the_target_and_a_run_cut_short() -> None:
    """The many-moves section (issue 21) says how many of the planned worlds ran, and
    whether each many-move planner meets the one-fifth ``needs_more_moves`` target."""
    import report_sections

    def row(reached: int, classes: dict[str, int], **kw: Any) -> dict[str, Any]:
        return {"goals": 10, "reached": reached, "failure_classes": classes, "pushes": 1,
                "planning_s": 1.0, **kw}  # fmt: skip

    st = {
        "worlds": 3, "worlds_planned": 200, "wall_s": 10.0, "workers": 2,
        "worlds_by_size": {"8x8": 1, "10x10": 1, "12x12": 1},
        "namo": row(8, {"needs_more_moves": 2}),
        "snamo": row(5, {"needs_more_moves": 5}),
        "stilman": row(8, {"no_plan": 2}, lost_vs_namo=0, budget_undecided=0),
        "snamo:max_moves=0": row(
            8, {"needs_more_moves": 1, "budget": 1}, lost_vs_snamo=1, budget_undecided=1,
            lost_goals=["w.yaml#0"],
        ),
    }  # fmt: skip
    ns = {"rows": [], "namosim_agent": {"available": False, "why": "not here"}}
    cases = ["`w.yaml#0`: looked at."]
    mm = {"study": st, "namosim": ns, "cases": cases}
    text = "\n".join(report_sections.many_moves_section(mm))
    assert "Only 3 of the 200 worlds" in text
    assert "Worlds per size: 8x8 1, 10x10 1, 12x12 1." in text
    assert "- `w.yaml#0`: looked at." in text
    assert "`snamo:max_moves=0`: 1 `needs_more_moves` + 0 `no_plan`" in text
    assert "+ 1 undecided + 0 without a plan (of its 1 `budget` goals" in text
    assert "= 2 against 5 `needs_more_moves` for `snamo`" in text
    # stilman's 2 no_plan goals count against the target as needs_more_moves would
    assert "`stilman`: 0 `needs_more_moves` + 2 `no_plan`" in text
    # and so does a budget goal nothing decided: 2 > 1.0
    assert "at most a fifth, 1.0: not met" in text and "at most a fifth, 0.4: not met" in text
    assert "`w.yaml#0`" in text
    st["snamo:max_moves=0"]["budget_undecided"] = 0  # a budget goal the checks decided
    st["snamo:max_moves=0"]["budget_no_plan"] = 1  # ... to have no plan: it counts
    text = "\n".join(report_sections.many_moves_section(mm))
    assert "= 2 against 5 `needs_more_moves` for `snamo`" in text
    st["snamo:max_moves=0"]["budget_no_plan"] = 0  # ... to have a plan: it does not
    text = "\n".join(report_sections.many_moves_section(mm))
    assert "= 1 against 5 `needs_more_moves` for `snamo`" in text
    assert "at most a fifth, 1.0: met" in text


def test_the_target_without_the_goals_no_plan_reaches_under_the_rules() -> None:
    """The many-moves section (issue 21) also counts the target with the goals that have
    no plan under the file's rules (docs/many_moves_no_plan.json) set aside on both sides:
    only those the run classed ``no_plan`` for the many-move planner and
    ``needs_more_moves`` for the one-move one; a listed goal classed otherwise is named
    and set aside from neither side."""
    import report_sections

    def row(classes: dict[str, int], named: dict[str, list[str]]) -> dict[str, Any]:
        return {"goals": 20, "reached": 10, "failure_classes": classes, "pushes": 1,
                "planning_s": 1.0, "goals_by_class": named}  # fmt: skip

    nmm = ["a.yaml#0", "b.yaml#0", "c.yaml#1", "d.yaml#0", "e.yaml#0"]
    st = {
        "worlds": 5, "wall_s": 1.0,
        "namo": row({"needs_more_moves": 5}, {"needs_more_moves": nmm}),
        "snamo": row({"needs_more_moves": 5}, {"needs_more_moves": nmm}),
        "stilman": row({"no_plan": 3}, {"no_plan": ["a.yaml#0", "b.yaml#0", "e.yaml#0"]}),
        "snamo:max_moves=0": row({"no_plan": 2}, {"no_plan": ["a.yaml#0", "e.yaml#0"]}),
    }  # fmt: skip
    by_rule = {"goals": {"a.yaml#0": "box_1 meets a table", "b.yaml#0": "box_2 too"}}
    ns = {"rows": [], "namosim_agent": {"available": False, "why": "not here"}}
    mm = {"study": st, "namosim": ns, "no_plan_by_rule": by_rule}
    text = "\n".join(report_sections.many_moves_section(mm))
    # the strict count is kept: 3 > 1.0, 2 > 1.0
    assert (
        "= 3 against 5 `needs_more_moves` for `namo` (the issue's target: at most a "
        "fifth, 1.0: not met)" in text
    )
    # stilman: a and b set aside on both sides: 1 against 3, 1 <= 0.6 is false
    assert (
        "`stilman` without the goals no plan reaches under the file's rules (below): 2 "
        "goals `no_plan` for it and `needs_more_moves` for `namo` set aside on both sides, "
        "1 against 3 (at most a fifth, 0.6: not met)." in text
    )
    # many-move S-NAMO: only a is no_plan there; b is named, set aside from neither side
    assert (
        "`snamo:max_moves=0` without the goals no plan reaches under the file's rules "
        "(below): 1 goal `no_plan` for it and `needs_more_moves` for `snamo` set aside on "
        "both sides, 1 against 4 (at most a fifth, 0.8: not met); listed but not `no_plan` "
        "for it and `needs_more_moves` for `snamo` in this run, so not set aside: "
        "`b.yaml#0`." in text
    )
    assert "- `a.yaml#0`: box_1 meets a table." in text
    st["namo"]["failure_classes"]["needs_more_moves"] = 15
    st["namo"]["goals_by_class"]["needs_more_moves"] = [*nmm, *(f"x{i}.yaml#0" for i in range(10))]
    text = "\n".join(report_sections.many_moves_section(mm))
    assert "set aside on both sides, 1 against 13 (at most a fifth, 2.6: met)." in text
    mm["no_plan_by_rule"] = {}
    assert "without the goals no plan reaches" not in "\n".join(
        report_sections.many_moves_section(mm)
    )


def test_a_budget_goal_counts_against_the_target_when_no_plan_was_found_in_the_truth() -> None:
    """``bench_many_moves``: a ``budget`` goal whose checks found no plan in the true world
    counts against issue 21's target, undecided (a check ran out of budget too) or ended
    (the search from where the robot gave up ended without one); one whose check found
    a plan, or whose diagnosis cannot be read, does not."""
    import json

    from bench_many_moves import _no_plan_in_truth

    def diag(**kw: Any) -> str:
        return json.dumps({"free_path": True, **kw})

    assert _no_plan_in_truth(diag(planner_in_truth=False, timed_out=True)) == "undecided"
    assert _no_plan_in_truth(diag(planner_in_truth=False, timed_out=False)) == "ended"
    assert _no_plan_in_truth(diag(planner_in_truth=True, timed_out=True)) is None
    assert _no_plan_in_truth(diag(timed_out=False)) is None  # the check did not run
    assert _no_plan_in_truth("not json") is None and _no_plan_in_truth(None) is None
