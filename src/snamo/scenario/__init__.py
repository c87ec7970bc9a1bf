"""snamo.scenario: the ``snamo/1`` scenario file format and the in-memory scenario.

Exports (lazily, so that importing :mod:`snamo.scenario.model` stays cheap):
``load_snamo_file``, ``scenario_from_dict``, ``scenario_from_yaml``,
``default_scenario_path`` (from :mod:`.load`); ``scenario_to_dict``, ``scenario_to_yaml``,
``save_scenario`` (from :mod:`.write`); ``LineMap`` (from :mod:`.yamlpos`).

This package knows the ``snamo/1`` format only (with ``world.map``, a ROS map:
:mod:`.rosmap`); the loader of every format, :func:`snamo.load_scenario`, is
:func:`snamo.importers.load_scenario`, one layer up.
"""

from __future__ import annotations

from snamo._lazy import lazy_exports

_EXPORTS = {
    "default_scenario_path": "snamo.scenario.load",
    "load_snamo_file": "snamo.scenario.load",
    "scenario_from_dict": "snamo.scenario.load",
    "scenario_from_yaml": "snamo.scenario.load",
    "save_scenario": "snamo.scenario.write",
    "scenario_to_dict": "snamo.scenario.write",
    "scenario_to_yaml": "snamo.scenario.write",
    "LineMap": "snamo.scenario.yamlpos",
}

__getattr__, __all__ = lazy_exports("snamo.scenario", _EXPORTS)
