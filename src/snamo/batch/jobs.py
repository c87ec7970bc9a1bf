"""Batch jobs: which runs a batch is made of, and how each one is keyed.

A batch is the cross product *scenario file x planner x seed*, each run under the
same :class:`JobSettings`. A job's :attr:`Job.key` hashes what determines its result
(the scenario file's *content*, the planner, the seed and the settings), so a
batch can be resumed after moving or renaming the scenario folder, and two runs
with different settings never shadow each other in one results table.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

#: Suffixes of the scenario files a folder argument contributes.
SCENARIO_SUFFIXES = (".yaml", ".yml", ".svg")
#: Sidecar files of imported formats (2019 worlds' goals), never scenarios themselves.
SIDECAR_SUFFIXES = (".goals.yaml", ".goals.yml")


class BatchError(ValueError):
    """Bad batch input (paths, planner names, seed ranges): a user error, not a bug."""


@dataclass(frozen=True)
class JobSettings:
    """Run settings shared by every job of a batch; all of them are part of the job key.

    ``overrides`` sets :class:`~snamo.planners.config.PlannerConfig` fields (ablations,
    e.g. ``{"opening_filter": False}``); the limits are :class:`SimOptions` fields.
    """

    occlusion: bool = False
    max_steps_per_goal: int = 20_000
    max_plans_per_goal: int = 200
    overrides: tuple[tuple[str, bool | int | float | str], ...] = ()
    #: Scale of the push model (``--push-noise``; None: the scenario's default, 1 with a
    #: ``push_model:``, else 0) and the closed loop's drift tolerance (issue 23).
    push_noise: float | None = None
    drift_tolerance: float = 0.15
    #: How pushed obstacles respond (:mod:`snamo.sim.executor`: kinematic, physics).
    executor: str = "kinematic"
    #: Give every goal not reached a failure class (``--no-diagnose``: False, the
    #: ``failure_class`` column then empty).
    diagnose: bool = True

    @classmethod
    def make(
        cls,
        occlusion: bool = False,
        overrides: dict[str, bool | int | float | str] | None = None,
        max_steps_per_goal: int = 20_000,
        max_plans_per_goal: int = 200,
        push_noise: float | None = None,
        drift_tolerance: float = 0.15,
        executor: str = "kinematic",
        diagnose: bool = True,
    ) -> JobSettings:
        """Settings with ``overrides`` given as a dict (stored sorted, for a stable key)."""
        return cls(
            occlusion,
            max_steps_per_goal,
            max_plans_per_goal,
            tuple(sorted((overrides or {}).items())),
            None if push_noise is None else float(push_noise),
            float(drift_tolerance),
            executor,
            bool(diagnose),
        )

    def as_dict(self) -> dict[str, Any]:
        """The settings as a dict (the job key's part); the push model's settings only
        when not their defaults, so that the keys of earlier batches stay valid."""
        d = asdict(self)
        d["overrides"] = dict(self.overrides)
        if self.push_noise is None:
            del d["push_noise"]
        if self.drift_tolerance == 0.15:
            del d["drift_tolerance"]
        if self.executor == "kinematic":  # the default keeps the keys of older batches
            del d["executor"]
        if self.diagnose:
            del d["diagnose"]
        return d


@dataclass(frozen=True)
class Job:
    """One run: a scenario file (identified by its content), a planner and a seed."""

    scenario_path: str
    scenario_sha256: str
    planner: str
    seed: int
    settings: JobSettings = field(default_factory=JobSettings)

    @property
    def key(self) -> str:
        """Resume key: hash of the scenario content, planner, seed and settings."""
        ident = {
            "scenario_sha256": self.scenario_sha256,
            "planner": self.planner,
            "seed": self.seed,
            "settings": self.settings.as_dict(),
        }
        text = json.dumps(ident, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]

    def label(self) -> str:
        return f"{Path(self.scenario_path).name} · {self.planner} · seed {self.seed}"


@dataclass
class JobList:
    """The expanded batch, in a deterministic order (file, then planner, then seed)."""

    jobs: list[Job]
    files: list[Path]
    #: Jobs dropped because another file with the same content gave the same key.
    duplicates: int = 0


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _is_scenario_file(p: Path) -> bool:
    name = p.name.lower()
    return (
        p.is_file()
        and p.suffix.lower() in SCENARIO_SUFFIXES
        and not name.endswith(SIDECAR_SUFFIXES)
        and not name.startswith(".")
    )


def collect_scenarios(paths: Iterable[str | Path]) -> list[Path]:
    """Scenario files from files and folders (the ``*.yaml``/``*.yml``/``*.svg`` directly
    inside a folder, sorted by name), in argument order, each file once."""
    out: list[Path] = []
    seen: set[Path] = set()
    for raw in paths:
        p = Path(raw).expanduser()
        if p.is_dir():
            found = sorted((f for f in p.iterdir() if _is_scenario_file(f)), key=lambda f: f.name)
            if not found:
                raise BatchError(f"{p}: no scenario files (*.yaml, *.yml, *.svg) in this folder")
        elif p.is_file():
            found = [p]
        else:
            raise BatchError(f"{p}: no such file or folder")
        for f in found:
            r = f.resolve()
            if r not in seen:
                seen.add(r)
                out.append(f)
    if not out:
        raise BatchError("no scenario files given")
    return out


_RANGE = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+)\s*)?$")


def parse_seeds(text: str) -> list[int]:
    """``"0-4"`` -> [0, 1, 2, 3, 4]; ``"0,3,7-9"`` -> [0, 3, 7, 8, 9] (order kept, no repeats)."""
    seeds: list[int] = []
    for part in text.split(","):
        if not part.strip():
            continue
        m = _RANGE.match(part)
        if m is None:
            raise BatchError(
                f"--seeds {text!r}: expected non-negative integers and ranges, e.g. 0-4 or 0,3,7-9"
            )
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) is not None else a
        if b < a:
            raise BatchError(f"--seeds {text!r}: range {a}-{b} is empty (write it low-high)")
        seeds.extend(s for s in range(a, b + 1) if s not in seeds)
    if not seeds:
        raise BatchError(f"--seeds {text!r}: no seed given")
    return seeds


def parse_planners(text: str) -> list[str]:
    """Comma-separated planner specs (a registered name, optionally with settings:
    ``snamo:opening_filter=false``), each checked by :func:`parse_planner_spec`."""
    from snamo.planners import available_planners, parse_planner_spec

    names: list[str] = []
    for p in text.split(","):
        p = p.strip()
        if p and p not in names:
            names.append(p)
    if not names:
        known = ", ".join(available_planners())
        raise BatchError(f"--planners {text!r}: no planner given; choose among {known}")
    for p in names:
        try:
            parse_planner_spec(p)
        except ValueError as e:
            raise BatchError(f"--planners {text!r}: {e}") from None
    return names


def expand_jobs(
    files: Sequence[Path],
    planners: Sequence[str],
    seeds: Sequence[int],
    settings: JobSettings | None = None,
) -> JobList:
    """Every (file, planner, seed) job, keyed by the file's content hash."""
    settings = settings or JobSettings()
    jobs: list[Job] = []
    keys: set[str] = set()
    dup = 0
    for f in files:
        try:
            digest = sha256_bytes(Path(f).read_bytes())
        except OSError as e:
            raise BatchError(f"{f}: cannot read the file ({e.strerror})") from None
        for planner in planners:
            for seed in seeds:
                job = Job(str(f), digest, planner, int(seed), settings)
                if job.key in keys:
                    dup += 1
                    continue
                keys.add(job.key)
                jobs.append(job)
    return JobList(jobs, list(files), dup)
