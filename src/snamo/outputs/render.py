"""Drawing a scenario with matplotlib: the whole picture, and every drawing name.

Object-oriented matplotlib only: a :class:`~matplotlib.figure.Figure` on an Agg
canvas, no ``pyplot`` state, no GUI backend. The parts live in three modules,
re-exported here (import them from here or from their module):

- :mod:`snamo.outputs.figure`: figure size and scale, the map axes, the subtitle,
  pixels (:func:`figure_to_rgb`) and :class:`BackgroundCache` (blitting);
- :mod:`snamo.outputs.layers`: one ``draw_*`` function per map layer, each
  returning a :class:`Layer` (:class:`RobotLayer` moves without new artists);
- :mod:`snamo.outputs.legend`: the scale bar, legend handles, entries and legend.

Frame: metres, x east, y north, equal aspect (no flipping).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.legend import Legend

from snamo.outputs.figure import (
    REFERENCE_SIZE_IN,
    BackgroundCache,
    Colour,
    _figure_of,
    _padded,
    _points_per_metre,
    _rgba,
    draw_subtitle,
    figure_size_in,
    figure_to_rgb,
    new_figure,
    padded_bounds,
    scale_of,
    set_figure_scale,
    style_map_axes,
)
from snamo.outputs.layers import (
    Layer,
    RobotLayer,
    _apply_hatch_colour,
    _cone_angles,
    _styled_collection,
    _tick,
    _wrap_label,
    draw_bounds,
    draw_goals,
    draw_obstacles,
    draw_robot,
    draw_robot_label,
    draw_taboo_zones,
    draw_walls,
    place_robot_label,
    polygon_path,
)
from snamo.outputs.legend import (
    LegendEntry,
    _badge_handles,
    _patch_handle,
    draw_legend,
    draw_scale_bar,
    goal_handle,
    knowledge_legend_entries,
    nice_length,
    plan_legend_entries,
    robot_handle,
    scenario_legend_entries,
    sensor_handle,
)
from snamo.outputs.style import PALETTE, Palette
from snamo.scenario.model import Scenario

__all__ = [
    "REFERENCE_SIZE_IN",
    "Axes",
    "BackgroundCache",
    "Colour",
    "Layer",
    "LegendEntry",
    "RobotLayer",
    "_apply_hatch_colour",
    "_badge_handles",
    "_cone_angles",
    "_figure_of",
    "_padded",
    "_patch_handle",
    "_points_per_metre",
    "_rgba",
    "_styled_collection",
    "_tick",
    "_wrap_label",
    "draw_bounds",
    "draw_goals",
    "draw_legend",
    "draw_map_layers",
    "draw_obstacles",
    "draw_robot",
    "draw_robot_label",
    "draw_scale_bar",
    "draw_scenario",
    "draw_subtitle",
    "draw_taboo_zones",
    "draw_walls",
    "figure_size_in",
    "figure_to_rgb",
    "goal_handle",
    "knowledge_legend_entries",
    "new_figure",
    "nice_length",
    "padded_bounds",
    "place_robot_label",
    "plan_legend_entries",
    "polygon_path",
    "render_scenario",
    "robot_handle",
    "scale_of",
    "scenario_legend_entries",
    "sensor_handle",
    "set_figure_scale",
    "style_map_axes",
]


def draw_scenario(
    ax: Axes, scenario: Scenario, *, labels: bool = True, palette: Palette = PALETTE
) -> dict[str, Layer | Legend]:
    """Every layer of a scenario's initial state, plus the legend and scale bar.

    Several robots: each in its colours (:meth:`Palette.for_robot`) with its id above
    its disc; robot 0's layers are ``"robot"`` and ``"goals"``, robot ``i``'s
    ``"robot:<id>"`` and ``"goals:<id>"``, the id labels ``"robot_labels"``.
    """
    world, robot = scenario.world, scenario.robot
    layers: dict[str, Layer | Legend] = {
        "bounds": draw_bounds(ax, world.bounds, palette=palette),
        "taboo": draw_taboo_zones(ax, world.taboo_zones, palette=palette),
        "walls": draw_walls(ax, world.walls, palette=palette),
        "obstacles": draw_obstacles(
            ax,
            world.obstacles,
            movable_classes=robot.movable_classes,
            push_only_classes=robot.push_only_classes,
            labels=labels,
            palette=palette,
        ),
    }
    labels_layer = Layer("robot_labels")
    for i, r in enumerate(scenario.robots):
        pal = palette.for_robot(i) if scenario.multi_robot else palette
        key = "" if i == 0 else f":{r.id}"
        layers[f"goals{key}"] = draw_goals(ax, r.goals, r.radius, palette=pal)
        layers[f"robot{key}"] = draw_robot(
            ax, r.start, r.radius, r.geometric, r.semantic, palette=pal
        )
        if scenario.multi_robot:
            labels_layer.artists.append(draw_robot_label(ax, r.start, r.radius, r.id, palette=pal))
    if scenario.multi_robot:
        layers["robot_labels"] = labels_layer
    if scenario.humans:
        from snamo.outputs.people_draw import draw_people

        layers["people"] = draw_people(ax, scenario, palette=palette)
    layers["scale_bar"] = draw_scale_bar(ax, palette=palette)
    layers["legend"] = draw_legend(
        ax, scenario_legend_entries(scenario, palette=palette, scale=scale_of(ax)), palette=palette
    )
    return layers


def draw_map_layers(ax: Axes, scenario: Scenario, layers: Sequence[str]) -> None:
    """Optional map layers under the world: ``"social"``, the social occupation cost of
    the true static map (the one report.json's placement costs use) as a heat map."""
    if "social" in layers:
        from snamo.outputs.social_draw import draw_social_cost
        from snamo.social.metrics import PlacementMetrics

        draw_social_cost(ax, PlacementMetrics(scenario).layer)


def render_scenario(
    scenario: Scenario,
    path: str | Path,
    dpi: float = 150.0,
    size: float = REFERENCE_SIZE_IN,
    *,
    palette: Palette = PALETTE,
    layers: Sequence[str] = (),
) -> Path:
    """Write a PNG picture of ``scenario`` (longer side ``size`` inches) and return its path.

    ``layers``: map layers drawn under the world (``"social"``: :func:`draw_map_layers`).
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = new_figure(scenario, size, dpi)
    draw_scenario(ax, scenario, palette=palette)
    draw_map_layers(ax, scenario, layers)
    fig.savefig(out, format="png", dpi=dpi, metadata={"Software": None})
    return out
