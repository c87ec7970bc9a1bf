"""snamo.worldgen: random ``snamo/1`` worlds of rooms, doorways and furniture.

Exports (lazily, so that importing the package costs nothing): ``generate_world``,
``generate_files``, ``build_world``, ``GeneratedWorld``, ``WorldOptions``, ``parse_size``,
``world_name``, ``auto_resolution`` (from :mod:`.generator`) and ``GenerationError``
(from :mod:`.layout`).
"""

from __future__ import annotations

from snamo._lazy import lazy_exports

_EXPORTS = {
    "GeneratedWorld": "snamo.worldgen.generator",
    "WorldOptions": "snamo.worldgen.generator",
    "auto_resolution": "snamo.worldgen.generator",
    "build_world": "snamo.worldgen.generator",
    "generate_files": "snamo.worldgen.generator",
    "generate_world": "snamo.worldgen.generator",
    "parse_size": "snamo.worldgen.generator",
    "world_name": "snamo.worldgen.generator",
    "GenerationError": "snamo.worldgen.layout",
}

__getattr__, __all__ = lazy_exports("snamo.worldgen", _EXPORTS)
