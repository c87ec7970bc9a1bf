"""``snamo run``'s live view (``--live [PORT]``, ``--live-speed``) and the run folder's
``scenario.yaml``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from snamo.cli.common import BadInput, err_console

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario
    from snamo.sim.multi import MultiRunResult
    from snamo.sim.simulator import RunResult


def check_live(port: int | None, speed: float) -> None:
    """``--live [PORT]`` and ``--live-speed`` before simulating (exit 2 if bad)."""
    if not 0.0 <= speed <= 1000.0:
        raise BadInput(f"--live-speed must be within 0..1000 (0: as fast as possible; got {speed})")
    if port is None:
        return
    if not 0 <= port <= 65535:
        raise BadInput(f"--live: the port must be within 0..65535 (0: any free port; got {port})")
    from snamo.outputs.live import LiveUnavailable
    from snamo.outputs.live import check_live as can_serve

    try:
        can_serve()
    except LiveUnavailable as e:
        raise BadInput(str(e)) from None


def serve(s: Scenario, result: RunResult | MultiRunResult, port: int, speed: float) -> None:
    """Serve the run to Foxglove until interrupted (``snamo run --live``)."""
    from snamo.outputs.live import HOST, serve_live

    pace = "as fast as it can" if speed == 0 else f"at {speed:g}x real time"

    def ready(p: int) -> None:
        err_console.print(
            f"serving the run on ws://{HOST}:{p} ({pace}): in Foxglove, Open connection, "
            "Foxglove WebSocket, that URL; it plays when a client subscribes, again for "
            "each new one. Ctrl-C to stop.",
            highlight=False,
            soft_wrap=True,
        )

    try:
        serve_live(s, result, port=port, speed=speed, on_ready=ready)
    except KeyboardInterrupt:
        err_console.print("stopped serving")
    except OSError as e:
        raise BadInput(f"--live {port}: {e}") from None


def write_scenario(s: Scenario, out: Path) -> Path:
    """``scenario.yaml``: the scenario as run, beside the trace (``snamo view`` reads it)."""
    from snamo.scenario.write import scenario_to_yaml

    path = out / "scenario.yaml"
    tmp = path.with_suffix(".yaml.part")
    tmp.write_text(scenario_to_yaml(s), encoding="utf-8")
    tmp.replace(path)
    return path
