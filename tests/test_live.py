"""``snamo run --live``: a run served to Foxglove over its WebSocket protocol
(snamo.outputs.live). A client of our own (the ``websockets`` package, speaking the
protocol: JSON ``advertise``/``subscribe``, binary message frames) connects on
127.0.0.1, subscribes to every channel and reads messages of each topic of the MCAP
log; the robot's poses decode (with rosbags' CDR reader) to the trace's."""

from __future__ import annotations

import asyncio
import json
import math
import struct
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from snamo.outputs.mcap_topics import TOPICS
from snamo.scenario.model import SensorSpec
from snamo.sim import run_scenario
from worlds import corridor_world

pytest.importorskip("foxglove", reason="foxglove-sdk (the extra live) is not installed")
websockets = pytest.importorskip("websockets")

from snamo.outputs.live import HOST, serve_live  # noqa: E402

#: The protocol's subprotocol names: the original, and foxglove-sdk's current one.
SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"]


@pytest.fixture(scope="module")
def run() -> Any:
    sensors = SensorSpec(0.0, 2.0, math.radians(120))
    s = corridor_world(knows="walls", geometric=sensors, semantic=sensors)
    return s, run_scenario(s, "snamo")


class Server:
    """serve_live in a thread, on a free port."""

    def __init__(self, s: Any, res: Any, speed: float, plays: int = 1) -> None:
        self.ready = threading.Event()
        self.stop = threading.Event()
        self.port = 0
        self.result: Any = None

        def on_ready(port: int) -> None:
            self.port = port
            self.ready.set()

        def target() -> None:
            self.result = serve_live(
                s, res, port=0, speed=speed, plays=plays, on_ready=on_ready, stop=self.stop
            )

        self.thread = threading.Thread(target=target, daemon=True)
        self.thread.start()
        assert self.ready.wait(60)

    def close(self) -> Any:
        self.stop.set()
        self.thread.join(10)
        return self.result


async def read_all(port: int, topics: set[str], seconds: float) -> dict[str, Any]:
    """Subscribe to every channel advertised; collect messages until each of ``topics``
    got one and the play is over (``seconds`` at most)."""
    got: dict[str, list[tuple[int, bytes]]] = {}
    url = f"ws://{HOST}:{port}"
    async with websockets.connect(url, subprotocols=SUBPROTOCOLS) as ws:
        channels: dict[str, dict[str, Any]] = {}
        subs: dict[int, str] = {}
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                m = await asyncio.wait_for(ws.recv(), 1.0)
            except websockets.ConnectionClosed:
                break  # the server has played the run and stopped
            except TimeoutError:
                if topics <= set(got):
                    break  # the play is over
                continue
            if isinstance(m, str):
                op = json.loads(m)
                if op["op"] == "advertise":
                    new = []
                    for c in op["channels"]:
                        channels[c["topic"]] = c
                        sid = len(subs) + 1
                        subs[sid] = c["topic"]
                        new.append({"id": sid, "channelId": c["id"]})
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
            elif m[0] == 1:  # message data: opcode, subscription id, log time, payload
                sid, log_time = struct.unpack_from("<IQ", m, 1)
                got.setdefault(subs[sid], []).append((log_time, m[13:]))
    return {"channels": channels, "messages": got}


def test_a_client_reads_every_topic_of_the_mcap_log(run: Any) -> None:
    s, res = run
    server = Server(s, res, speed=20.0)
    try:
        t0 = time.monotonic()
        out = asyncio.run(read_all(server.port, {t.name for t in TOPICS}, 60))
        took = time.monotonic() - t0
    finally:
        live = server.close()
    channels, got = out["channels"], out["messages"]
    assert set(channels) == {t.name for t in TOPICS}  # the same topics as the bag
    for t in TOPICS:  # the same types, as ROS 2 messages in CDR
        assert channels[t.name]["schemaName"] == t.msgtype
        assert channels[t.name]["encoding"] == "cdr"
        assert channels[t.name]["schemaEncoding"] == "ros2msg"
    assert set(got) == {t.name for t in TOPICS}
    steps = res.trace.steps
    assert len(got["/snamo/robot"]) == len(steps)  # every step, none dropped
    assert live.plays == 1 and live.messages["/snamo/robot"] == len(steps)
    # paced: 20x real time takes at least the run's simulated time / 20
    assert took >= steps[-1].t / 20 * 0.9
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    for k in (0, len(steps) // 2, len(steps) - 1):
        log_time, data = got["/snamo/robot"][k]
        msg = ts.deserialize_cdr(data, "geometry_msgs/msg/PoseStamped")
        assert (msg.pose.position.x, msg.pose.position.y) == pytest.approx(
            (steps[k].pose.x, steps[k].pose.y), abs=1e-9
        )
        assert log_time == round(steps[k].t * 1e9)  # stamps: simulation time, as the bag
        yaw = 2 * math.atan2(msg.pose.orientation.z, msg.pose.orientation.w)
        assert math.remainder(yaw - steps[k].pose.yaw, 2 * math.pi) == pytest.approx(0, abs=1e-9)


def _listening(port: int) -> list[str]:
    """The addresses a socket listens on at ``port`` (Linux: /proc/net/tcp, tcp6)."""
    out = []
    for name in ("tcp", "tcp6"):
        path = Path("/proc/net") / name
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            addr, hexport = local.split(":")
            if state == "0A" and int(hexport, 16) == port:
                out.append(addr)
    return out


def test_listens_on_localhost_only(run: Any) -> None:
    import socket

    s, res = run
    server = Server(s, res, speed=0.0, plays=1)
    try:
        with socket.create_connection((HOST, server.port), timeout=2):
            pass
        if not Path("/proc/net/tcp").exists():
            pytest.skip("no /proc/net/tcp to read the listening address from")
        # 127.0.0.1 in /proc/net/tcp's little-endian hex; never 0.0.0.0 or ::
        assert _listening(server.port) == ["0100007F"]
    finally:
        server.close()


def test_cli_live_options_are_checked_before_running() -> None:
    from typer.testing import CliRunner

    from snamo.cli.main import app

    runner = CliRunner()
    res = runner.invoke(app, ["run", "-q", "--live", "70000"])
    assert res.exit_code == 2 and "0..65535" in res.output
    res = runner.invoke(app, ["run", "-q", "--live", "--live-speed", "-1"])
    assert res.exit_code == 2 and "--live-speed" in res.output


def test_cli_live_without_foxglove_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.util

    from typer.testing import CliRunner

    from snamo.cli.main import app

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda n, *a: None if n == "foxglove" else real(n, *a)
    )
    res = CliRunner().invoke(app, ["run", "-q", "--live"])
    assert res.exit_code == 2 and "snamo[live]" in res.output


def test_several_robots_have_their_namespaces(run: Any) -> None:
    """A multi-robot run: the topics of its bag (mcap_topics.multi_topics), each robot's
    under its id; every robot's poses arrive."""
    from pathlib import Path as P

    from snamo.importers import load_scenario
    from snamo.outputs.mcap_topics import multi_topics, robot_namespaces
    from snamo.sim import run_scenario as run_any

    s = load_scenario(P(__file__).resolve().parent.parent / "examples" / "corridor_swap.yaml")
    res = run_any(s, None)
    names = robot_namespaces([r.id for r in s.robots])
    topics = {t.name for t in multi_topics([names[r.id] for r in s.robots])}
    server = Server(s, res, speed=50.0)
    try:
        out = asyncio.run(read_all(server.port, topics, 60))
    finally:
        server.close()
    assert set(out["channels"]) == topics
    for r in s.robots:
        poses = out["messages"][f"/{names[r.id]}/snamo/robot"]
        assert len(poses) == len(res.runs[r.id].trace.steps)
