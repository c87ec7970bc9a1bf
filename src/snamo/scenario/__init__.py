"""snamo.scenario: the ``snamo/1`` scenario file format and the in-memory scenario.

Exports (lazily, so that importing :mod:`snamo.scenario.model` stays cheap):
``load_scenario``, ``scenario_from_dict``, ``default_scenario_path``, ``IMPORTERS``,
``register_importer`` (from :mod:`.load`); ``scenario_to_dict``, ``scenario_to_yaml``,
``save_scenario`` (from :mod:`.write`); ``LineMap`` (from :mod:`.yamlpos`).
"""

from __future__ import annotations

from snamo._lazy import lazy_exports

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

__getattr__, __all__ = lazy_exports("snamo.scenario", _EXPORTS)
