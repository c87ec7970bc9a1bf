"""A run served live to Foxglove over its WebSocket protocol (``snamo run --live``).

The messages are those of the MCAP log, made by the same code
(:func:`snamo.outputs.mcap_log.run_messages`): the same topics, types (ROS 2 Humble
definitions and the ROS people stack's ``people_msgs``, schema encoding ``ros2msg``,
message encoding ``cdr``) and stamps
(simulation time from 0, as in the bag). The server (``foxglove-sdk``, the optional
extra ``live``) listens on 127.0.0.1 only. It waits for a client to subscribe, then
sends the run paced by the simulation clock: ``speed`` 1 is real time, 4 four times
faster, ``0`` as fast as it can. A client that subscribes to a latched topic during
play gets its latest message at once (as a late ROS subscriber of a transient-local
topic). When the run has been played the server waits for the next subscription and
plays it again, until ``plays`` runs (0: until interrupted).
"""

from __future__ import annotations

import importlib.util
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from snamo.outputs.mcap_log import run_messages
from snamo.outputs.style import PALETTE, Palette

if TYPE_CHECKING:
    from snamo.scenario.model import Scenario

__all__ = ["HOST", "LiveRun", "LiveUnavailable", "check_live", "serve_live"]

#: The only interface the server listens on.
HOST = "127.0.0.1"
#: Seconds given to a client to subscribe to the topics it wants once it subscribed to one.
SETTLE_S = 0.5


class LiveUnavailable(RuntimeError):
    """``foxglove-sdk`` is not installed (the optional extra ``live``)."""


def check_live() -> None:
    """Raise :class:`LiveUnavailable` unless the live view can run here."""
    if importlib.util.find_spec("foxglove") is None:
        raise LiveUnavailable(
            "--live needs the optional extra live (foxglove-sdk): pip install 'snamo[live]'"
        )


@dataclass
class LiveRun:
    """What a live session sent: messages per topic over all plays, and the plays."""

    port: int
    messages: dict[str, int] = field(default_factory=dict)
    plays: int = 0


class _Listener:
    """Wakes the player when a client subscribes; remembers which topics want their
    latched message again."""

    def __init__(self) -> None:
        self.cond = threading.Condition()
        self.subscribed = 0
        self.resend: set[str] = set()

    def on_subscribe(self, client: Any, channel: Any) -> None:
        with self.cond:
            self.subscribed += 1
            self.resend.add(str(channel.topic))
            self.cond.notify_all()

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        with self.cond:
            self.subscribed = max(0, self.subscribed - 1)


def serve_live(
    scenario: Scenario,
    result: Any,
    *,
    port: int = 8765,
    speed: float = 1.0,
    plays: int = 0,
    palette: Palette = PALETTE,
    on_ready: Callable[[int], None] | None = None,
    stop: threading.Event | None = None,
) -> LiveRun:
    """Serve the run on ``ws://127.0.0.1:port`` (``port`` 0: any free port, given to
    ``on_ready``), ``plays`` times (0: until ``stop`` is set or the process is
    interrupted). Raises :class:`LiveUnavailable` without foxglove-sdk and ``OSError``
    when the port cannot be bound."""
    check_live()
    import foxglove

    from snamo.outputs.mcap_topics import bag_typestore

    if speed < 0:
        raise ValueError(f"the live speed must be 0 (as fast as possible) or more, not {speed}")
    ts = bag_typestore()
    topics, emit = run_messages(scenario, result, ts, palette)
    types = {t.name: t.msgtype for t in topics}
    queue: list[tuple[str, int, bytes]] = []

    def put(topic: str, ns: int, msg: Any) -> None:
        queue.append((topic, ns, bytes(ts.serialize_cdr(msg, types[topic]))))

    emit(put)
    latched = {t.name for t in topics if t.latched}

    ctx = foxglove.Context()
    listener = _Listener()
    try:
        server = foxglove.start_server(
            name=f"snamo: {scenario.name}",
            host=HOST,
            port=port,
            server_listener=listener,
            context=ctx,
        )
    except Exception as e:  # the SDK raises its own error type for a port in use
        raise OSError(f"cannot serve on {HOST}:{port}: {e}") from None
    channels = {}
    for t in topics:
        text, _ = ts.generate_msgdef(t.msgtype, ros_version=2)
        schema = foxglove.Schema(name=t.msgtype, encoding="ros2msg", data=text.encode("utf-8"))
        channels[t.name] = foxglove.Channel(
            t.name, schema=schema, message_encoding="cdr", context=ctx
        )
    run = LiveRun(server.port, {t.name: 0 for t in topics})
    stop = stop or threading.Event()
    if on_ready is not None:
        on_ready(server.port)
    try:
        while not stop.is_set() and (plays == 0 or run.plays < plays):
            with listener.cond:  # wait for a subscriber
                while listener.subscribed == 0 and not stop.is_set():
                    listener.cond.wait(0.1)
            if stop.is_set():
                break
            stop.wait(SETTLE_S)  # let it subscribe to the rest
            _play(queue, channels, latched, listener, speed, stop, run)
            run.plays += 1
            with listener.cond:
                listener.resend.clear()
        stop.wait(SETTLE_S)  # the last messages leave before the server stops
    finally:
        server.stop()
    return run


def _play(
    queue: list[tuple[str, int, bytes]],
    channels: dict[str, Any],
    latched: set[str],
    listener: _Listener,
    speed: float,
    stop: threading.Event,
    run: LiveRun,
) -> None:
    """Send every message of the run once, paced by its stamps."""
    last: dict[str, tuple[int, bytes]] = {}
    with listener.cond:
        listener.resend.clear()
    t0 = time.monotonic()
    for topic, ns, data in queue:
        if stop.is_set():
            return
        if speed > 0:
            delay = t0 + ns / 1e9 / speed - time.monotonic()
            if delay > 0 and stop.wait(delay):
                return
        with listener.cond:
            again, listener.resend = listener.resend & set(last), set()
        for name in again:  # a late subscriber of a latched topic: its latest message
            channels[name].log(last[name][1], log_time=last[name][0])
            run.messages[name] += 1
        channels[topic].log(data, log_time=ns)
        run.messages[topic] += 1
        if topic in latched:
            last[topic] = (ns, data)
