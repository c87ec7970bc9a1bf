"""snamo.scenario: the ``snamo/1`` scenario file format and the in-memory scenario.

Exports (lazily, so that importing :mod:`snamo.scenario.model` stays cheap):
``load_scenario``, ``scenario_from_dict``, ``default_scenario_path``, ``IMPORTERS``,
``register_importer`` (from :mod:`.load`); ``scenario_to_dict``, ``scenario_to_yaml``,
``save_scenario`` (from :mod:`.write`); ``LineMap`` (from :mod:`.yamlpos`).
"""

from __future__ import annotations

from typing import Any

_EXPORTS = {
    "IMPORTERS": "snamo.scenario.load",
    "default_scenario_path": "snamo.scenario.load",
    "load_scenario": "snamo.scenario.load",
    "register_importer": "snamo.scenario.load",
    "scenario_from_dict": "snamo.scenario.load",
    "save_scenario": "snamo.scenario.write",
    "scenario_to_dict": "snamo.scenario.write",
    "scenario_to_yaml": "snamo.scenario.write",
    "LineMap": "snamo.scenario.yamlpos",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'snamo.scenario' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)
