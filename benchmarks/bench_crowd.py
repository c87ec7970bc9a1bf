"""The pedestrian model's cost: milliseconds per tick of :class:`snamo.people.crowd.Crowd`.

Generated worlds (``snamo generate`` parameters below) with 2, 5 and 10 people, one
robot standing at its start (an ORCA obstacle to them), the crowd stepped ``--ticks``
times at the simulator's default tick (0.1 s); the least of ``--repeat`` CPU times
(``time.process_time``) per case, so that other processes on a shared machine count
less. Prints one line per case::

    python benchmarks/bench_crowd.py [--ticks 600] [--repeat 3] [--seed 3]
"""

from __future__ import annotations

import argparse
import time

from snamo.people.crowd import Crowd, RobotDisc
from snamo.worldgen.generator import generate_world


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=600)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    for n in (2, 5, 10):
        s = generate_world(4, 8, (12.0, 10.0), a.seed, humans=n)
        r = s.robot
        best = float("inf")
        walking = 0
        for _ in range(a.repeat):
            c = Crowd(s.humans, s.world.copy(), 0.1, a.seed)
            robot = [RobotDisc(r.id, r.start.x, r.start.y, r.radius)]
            t0 = time.process_time()
            for _ in range(a.ticks):
                c.step(0.1, robot)
            best = min(best, time.process_time() - t0)
            walking = sum(1 for h in s.humans if h.route)
        print(
            f"{n:3d} people ({walking} walking a route), {a.ticks} ticks: "
            f"{1000 * best / a.ticks:.2f} ms CPU per tick"
        )


if __name__ == "__main__":
    main()
