"""A seeded generator of hostile scenario folders, for the CLI fuzz test and campaign.

Each mutant is a small folder: a scenario file (``entry``) and what it names (a ROS
map YAML and its image), made from the shipped examples, the embedded default, the
namosim SVGs and the 2019 worlds of tests/data, with the mutations a fuzzing round of
issue 25 used: hostile numbers (``1e-300``, ``5e-324``, ``.nan``, 400 digits), huge
lists and ids, repeated and cut lines, inserted bytes, map images with a corrupt header
or a non-digit, and paths naming a FIFO, a device, a folder or holding a NUL byte.

Used by ``tests/test_fuzz.py`` (a few mutants, derandomized) and by
``benchmarks/fuzz_cli.py`` (a campaign of hundreds, timed). The same seed gives the
same mutants on every machine.
"""

from __future__ import annotations

import os
import random
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
BASES = sorted(
    [
        *ROOT.glob("examples/*.yaml"),
        *ROOT.glob("src/snamo/data/*.yaml"),
        *DATA.glob("namosim/*.svg"),
        *DATA.glob("snamo-sim-2019/[0-9]*.yaml"),
    ]
)
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")
NUMBERS = ["1e-300", "5e-324", "1e300", "-1e308", ".nan", ".inf", "0", "-0.0", "9" * 400,
           "1e-9", "0.0013", "1e6", "-1e6", "0x1F", "'0.5'"]  # fmt: skip
SVG_NUMBERS = ["1e-300", "1e300", "nan", "inf", "0", "-1e-300", "9" * 400, "1e200"]

MAP_SCENARIO = """\
format: snamo/1
name: mapped
resolution: 0.1
world:
  map: {ref}
  walls: []
robot:
  radius: 0.2
  start: [1.0, 0.75, 0.0]
  goals: [[1.5, 1.0, 0.0]]
  sensors:
    geometric: {{min_range: 0.0, max_range: 2.0, fov_deg: 100.0}}
    semantic: {{min_range: 0.0, max_range: 2.0, fov_deg: 100.0}}
planner: {{algorithm: snamo, time_budget_s: 2.0}}
"""
MAP_YAML = (
    "image: {image}\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)


def room_pgm(w: int = 40, h: int = 30) -> bytes:
    """A binary PGM room: a 2-cell wall all round, free inside."""
    rows = []
    for r in range(h):
        rows.append(bytes(0 if r < 2 or r >= h - 2 or c < 2 or c >= w - 2 else 254
                          for c in range(w)))  # fmt: skip
    return f"P5\n{w} {h}\n255\n".encode() + b"".join(rows)


@dataclass
class Mutant:
    """A folder to write: ``files`` (relative path -> bytes, or ``None`` for a FIFO)."""

    name: str
    entry: str
    files: dict[str, bytes | None] = field(default_factory=dict)
    what: str = ""

    def write(self, folder: Path) -> Path:
        folder.mkdir(parents=True, exist_ok=True)
        for rel, data in self.files.items():
            p = folder / rel
            if data is None:
                if not p.exists():
                    os.mkfifo(p)
            else:
                p.write_bytes(data)
        return folder / self.entry


def _mutate_text(rng: random.Random, text: str, svg: bool) -> tuple[str, str]:
    kind = rng.choice(["number", "number", "lines", "cut", "bytes", "list", "id"])
    if kind == "number":
        spots = [m.span() for m in NUMBER.finditer(text)]
        if spots:
            a, b = rng.choice(spots)
            new = rng.choice(SVG_NUMBERS if svg else NUMBERS)
            return text[:a] + new + text[b:], f"number {text[a:b]!r} -> {new[:12]!r}"
    if kind == "lines":
        lines = text.splitlines()
        i = rng.randrange(len(lines))
        reps = rng.choice([0, 2, 50, 3000])
        lines[i : i + 1] = [lines[i]] * reps
        return "\n".join(lines) + "\n", f"line {i + 1} x{reps}"
    if kind == "cut":
        at = rng.randrange(len(text) + 1)
        return text[:at], f"cut at {at}"
    if kind == "list" and not svg:
        m = re.search(r"\[\[[^\]]*\]", text)
        if m:
            inner = m.group(0)[1:]
            n = rng.choice([1_000, 60_000, 200_000])
            return text[: m.start()] + "[" + ", ".join([inner] * n) + text[m.end() :], f"list x{n}"
    if kind == "id":
        m = re.search(r'\bid[:=]\s*"?', text)
        if m:
            n = rng.choice([201, 200_000])
            return text[: m.end()] + "x" * n + text[m.end() :], f"id of {n} chars"
    at = rng.randrange(len(text) + 1)
    junk = "".join(chr(rng.randrange(1, 0x3000)) for _ in range(rng.randrange(1, 8)))
    return text[:at] + junk + text[at:], f"bytes at {at}"


def _map_mutant(rng: random.Random, k: int) -> Mutant:
    image = room_pgm()
    kind = rng.choice(["p2", "p5", "trunc", "fifo-image", "fifo-map", "nul", "device", "folder",
                       "ok", "scale"])  # fmt: skip
    files: dict[str, bytes | None] = {}
    ref, img_name = "room.yaml", "room.pgm"
    if kind == "p2":
        files["room.pgm"] = b"P2\n4 4\n255\n" + b"255 x 255 255\n" * 4
    elif kind == "p5":
        i = rng.randrange(2, 12)
        files["room.pgm"] = image[:i] + bytes([rng.randrange(256)]) + image[i + 1 :]
    elif kind == "trunc":
        files["room.pgm"] = image[: rng.randrange(len(image))]
    elif kind == "fifo-image":
        files["room.pgm"] = None
    elif kind == "fifo-map":
        ref = "fifo.yaml"
        files["fifo.yaml"] = None
    elif kind == "nul":
        ref = '"room\\0.yaml"'
    elif kind == "device":
        ref = "/dev/zero"
    elif kind == "folder":
        ref = "."
    elif kind == "scale":
        files["room.pgm"] = image
        files["room.yaml"] = MAP_YAML.format(image=img_name).replace("0.05", "1e-300").encode()
    else:
        files["room.pgm"] = image
    files.setdefault("room.yaml", MAP_YAML.format(image=img_name).encode())
    files["scenario.yaml"] = MAP_SCENARIO.format(ref=ref).encode()
    return Mutant(f"map-{k:04d}-{kind}", "scenario.yaml", files, f"ROS map: {kind}")


def mutants(seed: int, count: int) -> Iterator[Mutant]:
    """``count`` mutants, the same for the same seed: ROS-map ones and text mutants."""
    rng = random.Random(seed)
    texts = {p: p.read_text(encoding="utf-8") for p in BASES}
    for k in range(count):
        if k % 4 == 3:
            yield _map_mutant(rng, k)
            continue
        base = rng.choice(BASES)
        text, what = texts[base], []
        for _ in range(rng.randint(1, 2)):
            text, w = _mutate_text(rng, text, base.suffix == ".svg")
            what.append(w)
        files: dict[str, bytes | None] = {base.name: text.encode("utf-8", errors="surrogatepass")}
        side = base.with_name(base.stem + ".goals.yaml")
        if side.is_file():
            files[side.name] = side.read_bytes()
        yield Mutant(f"text-{k:04d}-{base.stem}", base.name, files, "; ".join(what))


# --------------------------------------------------------------------------- the CLI on a mutant

#: The longest a refusal (exit 2) may take, seconds (issue 25: on a 2-core machine).
REFUSAL_S = 2.0


@dataclass
class Outcome:
    """One ``snamo`` command on a mutant."""

    args: list[str]
    returncode: int  # negative: killed by that signal
    seconds: float
    stderr: str
    timed_out: bool = False

    def problems(self) -> list[str]:
        """What is wrong with the outcome (empty: exit 0 or 2, one message, no trace)."""
        out = []
        if self.timed_out:
            out.append("hung (timed out)")
        elif self.returncode < 0:
            out.append(f"killed by signal {-self.returncode}")
        elif self.returncode not in (0, 2):
            out.append(f"exit {self.returncode}")
        if "Traceback" in self.stderr or "internal error" in self.stderr:
            out.append("a traceback or an internal error")
        if (
            self.returncode == 2
            and not self.stderr.strip().startswith("error:")
            and ("Usage:" not in self.stderr)
        ):
            out.append("exit 2 without an error message")
        return out


def snamo_exe() -> str:
    import sys

    return str(Path(sys.executable).parent / "snamo")


def run_cli(
    args: list[str], cwd: Path, timeout: float, env: dict[str, str] | None = None
) -> Outcome:
    """``snamo ARGS`` in a subprocess (so that a crash shows as a signal, not as ours)."""
    import subprocess
    import time

    full = {**os.environ, "COLUMNS": "200", **(env or {})}
    t0 = time.perf_counter()
    try:
        r = subprocess.run(
            [snamo_exe(), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout,
            env=full, stdin=subprocess.DEVNULL,
        )  # fmt: skip
    except subprocess.TimeoutExpired as e:
        err = e.stderr.decode() if isinstance(e.stderr, bytes) else (e.stderr or "")
        return Outcome(args, 0, time.perf_counter() - t0, err, timed_out=True)
    return Outcome(args, r.returncode, time.perf_counter() - t0, r.stderr)
