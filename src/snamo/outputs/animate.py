"""Pictures of a run: animation frames, GIF, MP4 and the final state as PNG.

Frame selection and encoding live here; what a frame shows is
:class:`~snamo.outputs.run_view.RunView`, the figures and frames
:mod:`snamo.outputs.frames` (re-exported here). The static background is drawn
once; each frame redraws only the moving artists over it
(:class:`~snamo.outputs.figure.BackgroundCache`). GIFs are encoded with Pillow
(one adaptive palette for the whole animation), MP4s with the optional
``imageio-ffmpeg``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from PIL import Image

from snamo.outputs.frames import (
    Animator,
    FrameSize,
    frame_count,
    multi_run_legend_entries,
    render_final_png,
    run_figure,
    run_legend_entries,
)
from snamo.outputs.replay import MultiResult, is_multi
from snamo.outputs.run_view import MultiRunView, RunView, state_colour
from snamo.outputs.style import PALETTE, Palette, hex_to_rgb

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario
    from snamo.sim.simulator import RunResult

__all__ = [
    "HOLD_LAST_S",
    "MAX_GIF_BYTES",
    "MAX_GIF_FRAMES",
    "AnimationStats",
    "AnimationTooLarge",
    "Animator",
    "FrameSize",
    "MultiRunView",
    "RunView",
    "default_every",
    "frame_count",
    "frame_indices",
    "gif_palette",
    "mp4_available",
    "multi_run_legend_entries",
    "render_final_png",
    "run_figure",
    "run_legend_entries",
    "state_colour",
    "write_animation",
]

#: A GIF gets at most about this many frames unless ``every`` is given.
MAX_GIF_FRAMES = 300

#: How long the last frame is held (seconds), so the final state can be read.
HOLD_LAST_S = 2.0

#: Largest GIF accepted, bytes of palette frames held in memory while encoding.
MAX_GIF_BYTES = 512 * 2**20


_DEFAULT_SIZE = FrameSize()


class AnimationTooLarge(ValueError):
    """The requested GIF would not fit the memory budget (:data:`MAX_GIF_BYTES`)."""


# ---------------------------------------------------------------------------
# Frame selection


def default_every(n_steps: int, max_frames: int = MAX_GIF_FRAMES) -> int:
    """The smallest ``k`` such that every k-th step gives at most ``max_frames`` frames
    (the last step, always shown, may add one)."""
    if n_steps <= 1:
        return 1
    return max(1, math.ceil((n_steps - 1) / max(1, max_frames - 1)))


def frame_indices(n_steps: int, every: int | None = None) -> list[int]:
    """Trace step indices of the frames: ``0, k, 2k, ...`` and always the last step."""
    if n_steps <= 0:
        return []
    k = default_every(n_steps) if every is None else every
    if k < 1:
        raise ValueError(f"every must be >= 1, got {k}")
    idx = list(range(0, n_steps, k))
    if idx[-1] != n_steps - 1:
        idx.append(n_steps - 1)
    return idx


# ---------------------------------------------------------------------------
# Encoding


@dataclass
class AnimationStats:
    """What writing an animation cost. Times in seconds."""

    frames: int = 0
    width: int = 0
    height: int = 0
    draw_s: float = 0.0  # drawing the frames (matplotlib)
    gif_s: float = 0.0  # palette + quantisation + writing the GIF
    mp4_s: float = 0.0  # piping frames to ffmpeg and closing it
    every: int = 1
    outputs: dict[str, Path] = field(default_factory=dict)

    @property
    def draw_fps(self) -> float:
        return self.frames / self.draw_s if self.draw_s > 0 else math.inf

    def summary(self) -> str:
        parts = [
            f"{self.frames} frames of {self.width}×{self.height} px (every {self.every})",
            f"drawn at {self.draw_fps:.0f} frames/s",
        ]
        if "gif" in self.outputs:
            parts.append(f"GIF encoded in {self.gif_s:.2f} s")
        if "mp4" in self.outputs:
            parts.append(f"MP4 encoded in {self.mp4_s:.2f} s")
        return ", ".join(parts)


def _key_colours(palette: Palette, extra: Sequence[str] = ()) -> list[str]:
    """Colours kept exact in a GIF's palette (the legend's meaning depends on them)."""
    cols = [*palette.knowledge.as_dict().values()]
    cols += [st.colour for st in palette.plan.as_dict().values()]
    cols += [palette.wall, palette.floor, palette.robot, palette.text, palette.goal_tick]
    return list(dict.fromkeys(c.upper() for c in [*cols, *extra]))


def gif_palette(
    samples: Sequence[np.ndarray], palette: Palette = PALETTE, extra: Sequence[str] = ()
) -> Image.Image:
    """One adaptive palette for a whole animation: median cut over sample frames,
    plus the key colours (and ``extra`` ones, e.g. the robots') exactly."""
    fixed = _key_colours(palette, extra)
    n_adaptive = 256 - len(fixed)
    montage = Image.fromarray(np.concatenate([np.asarray(f) for f in samples], axis=0))
    q = montage.quantize(n_adaptive, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    pal = (q.getpalette() or [])[: 3 * n_adaptive]
    pal += [0] * (3 * n_adaptive - len(pal))
    for c in fixed:
        pal += list(hex_to_rgb(c))
    img = Image.new("P", (1, 1))
    img.putpalette(pal)
    return img


def _ffmpeg() -> Any:
    try:
        import imageio_ffmpeg
    except ImportError as e:
        raise RuntimeError(
            "MP4 output needs the optional extra imageio-ffmpeg: pip install 'snamo[mp4]'"
        ) from e
    return imageio_ffmpeg


def mp4_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("imageio_ffmpeg") is not None


def write_animation(
    scenario: Scenario,
    result: RunResult | MultiResult,
    *,
    gif: str | Path | None = None,
    mp4: str | Path | None = None,
    every: int | None = None,
    fps: float = 10.0,
    size: FrameSize = _DEFAULT_SIZE,
    labels: bool = False,
    palette: Palette = PALETTE,
    layers: Sequence[str] = (),
) -> AnimationStats:
    """Draw the run's frames once and write them as a GIF and/or an MP4.

    Frames are the trace steps ``0, every, 2*every, ...`` and the last step
    (default ``every``: at most :data:`MAX_GIF_FRAMES` frames); the last frame
    is held :data:`HOLD_LAST_S` seconds. The GIF uses one adaptive palette
    (from sample frames, key colours exact) and Pillow's frame-difference
    cropping; the MP4 is H.264, yuv420p. A multi-robot result animates its ticks
    (every robot in each frame, its disc and line colours exact in the GIF palette).
    """
    if gif is None and mp4 is None:
        raise ValueError("nothing to write: give gif and/or mp4")
    if fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    n = frame_count(scenario, result)
    k = default_every(n) if every is None else every
    indices = frame_indices(n, k)
    stats = AnimationStats(frames=len(indices), every=k)
    ffmpeg = _ffmpeg() if mp4 is not None else None

    t0 = time.perf_counter()
    anim = Animator(scenario, result, size=size, labels=labels, palette=palette, layers=layers)
    first = anim.frame(indices[0])
    stats.height, stats.width = first.shape[:2]
    stats.draw_s += time.perf_counter() - t0
    if gif is not None and len(indices) * stats.width * stats.height > MAX_GIF_BYTES:
        # Pillow holds every frame (one byte a pixel) until the file is written.
        raise AnimationTooLarge(
            f"a GIF of {len(indices)} frames of {stats.width}×{stats.height} px would need "
            f"{len(indices) * stats.width * stats.height / 2**20:.0f} MiB; "
            "animate fewer steps (a larger --every), lower --dpi, or write an MP4"
        )

    pal_img: Image.Image | None = None
    gif_frames: list[Image.Image] = []
    if gif is not None:
        t0 = time.perf_counter()
        picks = sorted({indices[0], indices[len(indices) // 3], indices[2 * len(indices) // 3]})
        samples = [anim.frame(i) for i in picks] + [anim.frame(indices[-1])]
        stats.draw_s += time.perf_counter() - t0
        t0 = time.perf_counter()
        extra: list[str] = []
        if is_multi(result):
            for i in range(len(scenario.robots)):
                extra += [palette.robot_fill(i), palette.robot_line(i)]
        pal_img = gif_palette(samples, palette, extra)
        stats.gif_s += time.perf_counter() - t0

    writer = None
    if mp4 is not None:
        assert ffmpeg is not None
        Path(mp4).parent.mkdir(parents=True, exist_ok=True)
        writer = ffmpeg.write_frames(
            str(mp4),
            (stats.width, stats.height),
            fps=fps,
            codec="libx264",
            pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p",
            macro_block_size=2,
            quality=7,
            ffmpeg_log_level="error",
            output_params=["-movflags", "+faststart"],
        )
        writer.send(None)
    try:
        for j, idx in enumerate(indices):
            if j == 0:
                rgb = first
            else:
                t0 = time.perf_counter()
                rgb = anim.frame(idx)
                stats.draw_s += time.perf_counter() - t0
            if pal_img is not None:
                t0 = time.perf_counter()
                gif_frames.append(
                    Image.fromarray(rgb).quantize(palette=pal_img, dither=Image.Dither.NONE)
                )
                stats.gif_s += time.perf_counter() - t0
            if writer is not None:
                t0 = time.perf_counter()
                data = np.ascontiguousarray(rgb)
                reps = 1 if j < len(indices) - 1 else max(1, round(HOLD_LAST_S * fps))
                for _ in range(reps):
                    writer.send(data)
                stats.mp4_s += time.perf_counter() - t0
    finally:
        if writer is not None:
            t0 = time.perf_counter()
            writer.close()
            stats.mp4_s += time.perf_counter() - t0
    if mp4 is not None:
        stats.outputs["mp4"] = Path(mp4)
    if gif is not None:
        t0 = time.perf_counter()
        out = Path(gif)
        out.parent.mkdir(parents=True, exist_ok=True)
        frame_ms = max(20, 10 * round(100.0 / fps))  # GIF delays are in centiseconds
        durations = [frame_ms] * len(gif_frames)
        durations[-1] = max(frame_ms, int(HOLD_LAST_S * 1000))
        gif_frames[0].save(
            out,
            format="GIF",
            save_all=True,
            append_images=gif_frames[1:],
            duration=durations,
            loop=0,
            optimize=True,
            disposal=1,
        )
        stats.gif_s += time.perf_counter() - t0
        stats.outputs["gif"] = out
    return stats
