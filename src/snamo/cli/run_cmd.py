"""``snamo run`` and ``snamo compare``: simulate a scenario end to end."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from snamo.cli.common import BadInput, console, err_console, handle_errors, load_or_default

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult

PLANNERS = ("navigation", "namo", "snamo")


def parse_goals(values: list[str] | None) -> list[tuple[float, float, float]]:
    """``--goal x,y[,yaw_deg]`` values as (x, y, yaw radians)."""
    goals = []
    for v in values or []:
        try:
            parts = [float(p) for p in v.split(",")]
        except ValueError:
            parts = []
        if len(parts) not in (2, 3):
            raise BadInput(f"--goal {v!r}: expected x,y or x,y,yaw_deg in metres and degrees")
        x, y = parts[0], parts[1]
        yaw = math.radians(parts[2]) if len(parts) == 3 else 0.0
        goals.append((x, y, yaw))
    return goals


def prepare(scenario_path: Path | None, goals: list[str] | None) -> Scenario:
    """Load the scenario; ``--goal`` replaces its goals (validated like the file's)."""
    from snamo.scenario.load import scenario_from_dict
    from snamo.scenario.write import scenario_to_dict

    s = load_or_default(scenario_path)
    extra = parse_goals(goals)
    if extra:
        data = scenario_to_dict(s)
        data["robot"]["goals"] = [[x, y, math.degrees(yaw)] for x, y, yaw in extra]
        src = str(s.source) if s.source else "<embedded default>"
        s2 = scenario_from_dict(data, source=f"{src} with --goal", base_dir=None)
        s2.source = s.source
        return s2
    return s


def simulate(
    s: Scenario, planner: str, seed: int, occlusion: bool, show_progress: bool
) -> RunResult:
    from snamo.sim.simulator import SimOptions, Simulation

    sim = Simulation(s, planner, seed, SimOptions(occlusion=occlusion))
    if not show_progress:
        return sim.run()
    n_goals = len(s.robot.goals)
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        console=err_console,
        transient=True,
    ) as bar:
        task = bar.add_task(f"{s.name} · {planner}", total=n_goals, info="")

        def progress(goal: int, steps: int) -> None:
            if steps % 10 == 0:
                bar.update(task, completed=goal, info=f"goal {goal + 1}/{n_goals}, step {steps}")

        result = sim.run(progress)
        bar.update(task, completed=n_goals)
    return result


def goal_table(result: RunResult, title: str) -> Table:
    rep = result.report
    t = Table(title=title, title_justify="left")
    for col in (
        "goal",
        "reached",
        "transit m",
        "push m",
        "pushes",
        "moved",
        "taboo",
        "obs.",
        "replans",
        "plan s",
        "steps",
    ):
        t.add_column(col, justify="right")
    for g in rep.goals:
        t.add_row(
            str(g.index + 1),
            "[green]yes[/]" if g.reached else f"[red]no[/] ({g.failure})",
            f"{g.transit_length:.2f}",
            f"{g.push_length:.2f}",
            str(g.pushes),
            ", ".join(m.id for m in g.moved) or "-",
            f"{g.taboo_intrusions}"
            + (f" ({g.taboo_intrusion_area:.2f} m²)" if g.taboo_intrusions else ""),
            str(g.observations),
            str(g.replans),
            f"{g.planning_time_s:.3f}",
            str(g.steps),
        )
    tot = rep.totals()
    t.add_row(
        "all",
        f"{tot['reached']}/{tot['goals']}",
        f"{tot['transit_length']:.2f}",
        f"{tot['push_length']:.2f}",
        str(tot["pushes"]),
        str(tot["obstacles_moved"]),
        str(tot["taboo_intrusions"]),
        str(tot["observations"]),
        str(tot["replans"]),
        f"{tot['planning_time_s']:.3f}",
        str(tot["steps"]),
        style="bold",
    )
    return t


def write_json(path: Path, data: object) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    def run(
        scenario: Path | None = typer.Argument(
            None,
            help="Scenario file (snamo/1 YAML or an importable format). "
            "Default: the paper's two-room experiment.",
        ),
        planner: str | None = typer.Option(
            None,
            "--planner",
            "-p",
            help="navigation | namo | snamo (default: the file's planner.algorithm).",
        ),
        out: Path = typer.Option(
            Path("snamo-out"), "--out", "-o", help="Folder for report.json and trace.jsonl."
        ),
        seed: int = typer.Option(
            0, "--seed", help="Seed (runs are deterministic for a scenario and seed)."
        ),
        goal: list[str] | None = typer.Option(
            None,
            "--goal",
            help="x,y[,yaw_deg]: replaces the scenario's goals (repeatable, in order).",
        ),
        occlusion: bool = typer.Option(
            False, "--occlusion", help="Sensors: walls and obstacles hide what is behind them."
        ),
        trace: bool = typer.Option(True, "--trace/--no-trace", help="Write trace.jsonl."),
        quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar or table."),
    ) -> None:
        """Simulate a scenario: sense, plan, execute, re-plan, goal after goal."""
        s = prepare(scenario, goal)
        name = planner or s.planner.algorithm
        if name not in PLANNERS:
            raise BadInput(f"--planner {name!r}: choose one of {', '.join(PLANNERS)}")
        result = simulate(s, name, seed, occlusion, not quiet)
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "report.json", result.report.to_dict())
        if trace:
            result.trace.write_jsonl(out / "trace.jsonl")
        if not quiet:
            console.print(goal_table(result, f"{s.name} · {name} · seed {seed}"))
            console.print(
                f"wrote {out / 'report.json'}" + (f" and {out / 'trace.jsonl'}" if trace else "")
            )

    @app.command()
    @handle_errors
    def compare(
        scenario: Path | None = typer.Argument(
            None, help="Scenario file. Default: the two-room experiment."
        ),
        planners: str = typer.Option(
            "namo,snamo", "--planners", help="Comma-separated planner names."
        ),
        out: Path = typer.Option(Path("snamo-out"), "--out", "-o", help="Folder for compare.json."),
        seed: int = typer.Option(0, "--seed"),
        goal: list[str] | None = typer.Option(None, "--goal", help="x,y[,yaw_deg], repeatable."),
        occlusion: bool = typer.Option(False, "--occlusion"),
        quiet: bool = typer.Option(False, "--quiet", "-q"),
    ) -> None:
        """Run several planners on one scenario and print their metrics side by side."""
        s = prepare(scenario, goal)
        names = [p.strip() for p in planners.split(",") if p.strip()]
        bad = [p for p in names if p not in PLANNERS]
        if bad or not names:
            raise BadInput(f"--planners {planners!r}: choose among {', '.join(PLANNERS)}")
        results = {p: simulate(s, p, seed, occlusion, not quiet) for p in names}
        table = Table(title=f"{s.name} · seed {seed}", title_justify="left")
        table.add_column("metric")
        for p in names:
            table.add_column(p, justify="right")
        totals = {p: r.report.totals() for p, r in results.items()}
        rows = [
            ("goals reached", lambda t: f"{t['reached']}/{t['goals']}"),
            ("transit length (m)", lambda t: f"{t['transit_length']:.2f}"),
            ("push length (m)", lambda t: f"{t['push_length']:.2f}"),
            ("pushes", lambda t: str(t["pushes"])),
            ("failed pushes", lambda t: str(t["failed_pushes"])),
            ("obstacles moved", lambda t: str(t["obstacles_moved"])),
            ("taboo intrusions", lambda t: str(t["taboo_intrusions"])),
            ("taboo area (m²)", lambda t: f"{t['taboo_intrusion_area']:.2f}"),
            ("observations", lambda t: str(t["observations"])),
            ("plans / replans", lambda t: f"{t['plans']} / {t['replans']}"),
            ("planning time (s)", lambda t: f"{t['planning_time_s']:.3f}"),
            ("steps", lambda t: str(t["steps"])),
        ]
        for label, fmt in rows:
            table.add_row(label, *(fmt(totals[p]) for p in names))
        data = {
            "scenario": s.name,
            "seed": seed,
            "planners": {p: r.report.to_dict() for p, r in results.items()},
        }
        write_json(out / "compare.json", data)
        if not quiet:
            console.print(table)
            console.print(f"wrote {out / 'compare.json'}")
