"""The social occupation cost as a heat map under the world (matplotlib)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes

from snamo.outputs.layers import Layer
from snamo.social.layer import SocialCostLayer

#: Under the taboo zones (1.0) and the walls (2.0), above the bounds' frame (0.5).
ZORDER_SOCIAL = 0.8
CMAP = "YlOrRd"


def draw_social_cost(
    ax: Axes,
    layer: SocialCostLayer,
    *,
    alpha: float = 0.8,
    colorbar: bool = True,
    cmap: str = CMAP,
) -> Layer:
    """Draw ``layer.cost`` (absolute scale 0..1, blocked cells transparent).

    With ``colorbar``, a small bar labelled "social cost" right of the map, under the legend.
    """
    f = layer.frame
    extent = (f.xmin, f.xmin + f.nx * f.resolution, f.ymin, f.ymin + f.ny * f.resolution)
    img = np.ma.masked_array(layer.cost, mask=~layer.free)
    im = ax.imshow(
        img,
        origin="lower",
        extent=extent,
        cmap=cmap,
        vmin=0.0,
        vmax=1.0,
        alpha=alpha,
        interpolation="nearest",
        zorder=ZORDER_SOCIAL,
    )
    out = Layer("social", [im])
    if colorbar:
        cax = ax.inset_axes((1.04, 0.12, 0.018, 0.28))  # beside the map, under the legend
        bar = ax.figure.colorbar(im, cax=cax, ticks=[0.0, 0.5, 1.0])
        bar.ax.tick_params(labelsize=6, length=2, pad=1)
        bar.set_label("social cost", fontsize=6, labelpad=1)
        out.artists.append(cax)
    # imshow resets the limits to the image: keep the map's own
    return out
