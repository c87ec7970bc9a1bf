"""The social occupation cost layer (issue 11): see :mod:`snamo.social.layer`."""

from snamo.social.layer import AUTHORS_TABLE, SocialCostLayer, SocialCostParams
from snamo.social.static import static_polygons, world_static_polygons

__all__ = [
    "AUTHORS_TABLE",
    "SocialCostLayer",
    "SocialCostParams",
    "static_polygons",
    "world_static_polygons",
]
