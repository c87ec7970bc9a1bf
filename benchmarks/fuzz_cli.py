"""A fuzz campaign on the command line: no input crashes or hangs snamo (issue 25).

Run ``python benchmarks/fuzz_cli.py [--count N] [--seed S] [--run-every K] [--json FILE]``.

Writes ``N`` mutants of the shipped scenario files (``tests/fuzz_corpus.py``: hostile
numbers, huge lists and ids, cut and repeated lines, inserted bytes, corrupt ROS map
images, FIFOs, devices, folders and NUL bytes named as map files) and runs
``snamo validate`` on each, and ``snamo run`` on every K-th one (also those that
validate: a valid mutant must run to the end). Each command runs as a whole process:
every outcome must be exit 0 or 2, with one message and no traceback, and no signal;
every refusal (exit 2) should come within ``REFUSAL_S`` (2 s). Prints the counts,
the slowest refusals and every broken promise; exits 1 if any.

The suite's ``tests/test_fuzz.py`` runs a few of the same mutants (seed 0); this is the
long version. Under ``NUMBA_BOUNDSCHECK=1`` an out-of-bounds access in a kernel shows
as an error (exit 1, "internal error"), not a crash.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from fuzz_corpus import REFUSAL_S, Outcome, mutants, run_cli


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--run-every", type=int, default=5, help="also `snamo run` every K-th")
    ap.add_argument("--timeout", type=float, default=120.0, help="a command's hang limit, s")
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args()
    outcomes: list[tuple[str, str, Outcome]] = []
    with tempfile.TemporaryDirectory() as d:
        for k, m in enumerate(mutants(a.seed, a.count)):
            folder = Path(d) / m.name
            entry = m.write(folder)
            o = run_cli(["validate", str(entry)], folder, a.timeout)
            outcomes.append((m.name, m.what, o))
            if k % a.run_every == 0:
                args = ["run", str(entry), "-q", "--no-trace", "-o", str(folder / "out")]
                outcomes.append((m.name, m.what, run_cli(args, folder, a.timeout)))
            print(f"\r{k + 1}/{a.count}", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    broken = [(n, w, o, o.problems()) for n, w, o in outcomes if o.problems()]
    refusals = [o.seconds for _, _, o in outcomes if o.returncode == 2]
    slow = sorted(
        ((o.seconds, n, o.args[0]) for n, _, o in outcomes if o.returncode == 2), reverse=True
    )
    by_code: dict[str, int] = {}
    for _, _, o in outcomes:
        key = f"{o.args[0]} exit {o.returncode}"
        by_code[key] = by_code.get(key, 0) + 1
    print(f"{len(outcomes)} commands on {a.count} mutants (seed {a.seed}):")
    for key in sorted(by_code):
        print(f"  {key}: {by_code[key]}")
    if refusals:
        print(
            f"refusals (exit 2): median {statistics.median(refusals):.2f} s, "
            f"max {max(refusals):.2f} s; over {REFUSAL_S:g} s: "
            f"{sum(t > REFUSAL_S for t in refusals)}"
        )
        for t, n, cmd in slow[:5]:
            print(f"  {t:.2f} s  {cmd} {n}")
    for n, w, o, probs in broken:
        print(f"BROKEN {n} ({w}): {o.args[0]}: {', '.join(probs)}\n  {o.stderr[-400:]}")
    if a.json is not None:
        a.json.write_text(
            json.dumps(
                {
                    "seed": a.seed,
                    "count": a.count,
                    "commands": by_code,
                    "refusal_median_s": statistics.median(refusals) if refusals else None,
                    "refusal_max_s": max(refusals) if refusals else None,
                    "broken": [[n, w, o.args[0], p] for n, w, o, p in broken],
                },
                indent=2,
            )
        )
    return 1 if broken else 0


if __name__ == "__main__":
    raise SystemExit(main())
