"""The match as a Zenoh service: a real `spikeball match` process, real clients on loopback."""

from __future__ import annotations

import json
import os
import random
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import zenoh

from server.wire import MatchKeys, ZenohConfig, decode_state, open_session
from sim.panda import panda_description_dir


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_match(port: int, match_id: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "server", "match", "--listen", f"tcp/127.0.0.1:{port}",
         "--match-id", match_id, *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


class Client:
    """A test client: subscriptions to state, game and events, and commands."""

    def __init__(self, port: int, match_id: str) -> None:
        self.keys = MatchKeys(match_id)
        self.session = open_session(ZenohConfig(connect=(f"tcp/127.0.0.1:{port}",)))
        self.lock = threading.Lock()
        self.states: list = []
        self.games: list[dict] = []
        self.events: list[dict] = []
        self._subs = [
            self.session.declare_subscriber(self.keys.state, self._on_state),
            self.session.declare_subscriber(self.keys.game, self._on_game),
            self.session.declare_subscriber(self.keys.events, self._on_event),
        ]

    def _on_state(self, sample) -> None:
        message = decode_state(sample.payload.to_bytes())
        with self.lock:
            self.states.append((time.monotonic(), message))

    def _on_game(self, sample) -> None:
        with self.lock:
            self.games.append(json.loads(sample.payload.to_bytes()))

    def _on_event(self, sample) -> None:
        with self.lock:
            self.events.append(json.loads(sample.payload.to_bytes()))

    def get(self, key: str, payload: bytes | str | None = None, timeout: float = 5.0):
        replies = list(self.session.get(key, payload=payload, timeout=timeout))
        assert len(replies) == 1, f"{len(replies)} replies from {key}"
        reply = replies[0]
        assert reply.ok is not None, reply.err.payload.to_string()
        return reply.ok.payload.to_bytes()

    def cmd(self, obj) -> dict:
        payload = obj if isinstance(obj, (bytes, str)) else json.dumps(obj)
        return json.loads(self.get(self.keys.cmd, payload))

    def game(self) -> dict:
        return json.loads(self.get(self.keys.game))

    def wait(self, predicate, timeout: float = 10.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return
            time.sleep(0.02)
        raise AssertionError("timed out waiting")

    def close(self) -> None:
        for sub in self._subs:
            sub.undeclare()
        self.session.close()


def _connect(proc: subprocess.Popen, port: int, match_id: str) -> Client:
    """A client of the match `proc` once it answers (retrying while it starts)."""
    deadline = time.monotonic() + 30
    while True:
        client = None
        try:
            client = Client(port, match_id)
            client.game()
            return client
        except (RuntimeError, AssertionError):
            if client is not None:
                client.close()
            if time.monotonic() > deadline or proc.poll() is not None:
                raise
            time.sleep(0.3)


@pytest.fixture(scope="module")
def served():
    """One match process at real time and a client connected to it."""
    port, match_id = _free_port(), f"test-{os.getpid()}"
    proc = _start_match(port, match_id, "--seed", "3")
    client = None
    try:
        client = _connect(proc, port, match_id)
        states = client.states
        client.wait(lambda: len(states) > 5, timeout=20)
        yield proc, client
    finally:
        if client is not None:
            client.close()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=10)


def test_state_stream_runs_at_its_rate_with_the_scenes_bodies(served):
    _, client = served
    client.cmd({"op": "resume"})
    time.sleep(0.3)
    with client.lock:
        start = len(client.states)
    time.sleep(2.0)
    with client.lock:
        window = client.states[start:]
    rate = len(window) / 2.0
    assert rate >= 45.0, f"{rate:.1f} state messages per second"
    seqs = [m.seq for _, m in window]
    times = [m.time for _, m in window]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)
    assert times[-1] - times[0] == pytest.approx(2.0 * (len(window) - 1) / len(window), abs=0.35)
    scene = json.loads(client.get(client.keys.scene))
    assert window[-1][1].poses.shape == (len(scene["bodies"]), 7)
    assert scene["schema"] == window[-1][1].schema == 1


def test_a_late_joiner_gets_the_game_state_at_once_and_every_second(served):
    _, client = served
    game = client.game()
    assert {"schema", "match_id", "time", "running", "phase", "score", "games_won", "server",
            "receiver", "possession", "touches", "params", "history"} <= set(game)  # fmt: skip
    assert game["match_id"] == client.keys.match_id and game["params"]["gravity"] in (True, False)
    count = len(client.games)
    time.sleep(1.3)
    assert len(client.games) > count


def test_pause_stops_sim_time_and_resume_goes_on(served):
    _, client = served
    reply = client.cmd({"op": "pause"})
    assert reply["ok"] and reply["game"]["running"] is False
    t = reply["game"]["time"]
    time.sleep(0.5)
    assert client.game()["time"] == t
    with client.lock:
        last = client.states[-1][1].time
    assert last == pytest.approx(t, abs=1e-6)
    stepped = client.cmd({"op": "step", "seconds": 0.25})
    assert stepped["game"]["time"] == pytest.approx(t + 0.25, abs=0.0015)
    assert stepped["game"]["running"] is False
    assert client.cmd({"op": "resume"})["game"]["running"] is True
    time.sleep(0.5)
    assert client.game()["time"] > t + 0.5


def test_set_changes_parameters_all_or_none(served):
    _, client = served
    reply = client.cmd({"op": "set", "params": {"gravity": False, "ball_speed": 1.5}})
    assert reply["ok"] and reply["game"]["params"]["gravity"] is False
    assert reply["game"]["params"]["ball_speed"] == 1.5
    bad = client.cmd({"op": "set", "params": {"gravity": True, "ball_speed": 9}})
    assert not bad["ok"] and "ball_speed" in bad["error"] and "[0.25, 3.0]" in bad["error"]
    params = client.game()["params"]
    assert params["gravity"] is False and params["ball_speed"] == 1.5  # Nothing of it applied.
    assert client.cmd({"op": "set", "params": {"gravity": True, "ball_speed": 1.0}})["ok"]
    described = json.loads(client.get(client.keys.params))["params"]
    assert described["ball_speed"]["range"] == [0.25, 3.0] and described["gravity"]["value"]


def test_seek_and_rewind_move_sim_time_and_play_resumes_with_the_same_events(served):
    _, client = served
    client.cmd({"op": "pause"})
    now = client.game()["time"]
    with client.lock:
        before = [e for e in client.events if now - 3.0 <= e["time"] <= now - 1.0]
    reply = client.cmd({"op": "seek", "t": now - 3.0})
    assert reply["ok"] and reply["game"]["time"] == pytest.approx(now - 3.0, abs=1e-6)
    assert reply["game"]["running"] is False  # A seek keeps the paused state.
    with client.lock:
        mark = len(client.events)
    client.cmd({"op": "step", "seconds": 2.0})
    with client.lock:
        again = [e for e in client.events[mark:] if e["time"] <= now - 1.0]
    assert again == before
    back = client.cmd({"op": "rewind", "seconds": 1.0})
    assert back["game"]["time"] == pytest.approx(now - 2.0, abs=1e-6)
    assert client.cmd({"op": "resume"})["game"]["running"] is True


@pytest.mark.parametrize(
    ("payload", "message"),
    [
        (b"{not json", "malformed JSON"),
        (b"\xff\xfe", "not UTF-8"),
        ('{"op": "teleport"}', "unknown op 'teleport'"),
        ('["pause"]', "a command is a JSON object"),
        ('{"op": "pause", "now": true}', "`pause` takes no field(s) ['now']"),
        ('{"op": "seek"}', "`seek` needs the field `t`"),
        ('{"op": "seek", "t": true}', "`seek.t` must be a finite number, got True"),
        ('{"op": "seek", "t": NaN}', "NaN is not allowed"),
        ('{"op": "seek", "t": 1e999}', "`seek.t` must be a finite number"),
        ('{"op": "seek", "t": -5}', "outside the recorded history"),
        ('{"op": "step", "seconds": 0}', "`step.seconds` must be in (0, 10.0]"),
        ('{"op": "reset", "seed": -1}', "`reset.seed` must be an integer"),
        ('{"op": "set", "params": {"warp": 1}}', "unknown parameter 'warp'"),
        ('{"op": "set", "params": {"points_to_win": 2.5}}', "`points_to_win` must be an integer"),
        ('{"op": "set", "params": {"gravity": 1}}', "`gravity` must be true or false"),
        ('{"op": "set", "params": {}}', "`set.params` is empty"),
        (b"{" + b" " * 1_048_576 + b"}", "at most 65536 accepted"),
    ],
)
def test_bad_commands_get_an_error_naming_the_problem_and_change_nothing(served, payload, message):
    _, client = served
    before = client.game()
    reply = client.cmd(payload)
    assert reply["ok"] is False and message in reply["error"], reply
    after = client.game()
    assert after["params"] == before["params"] and after["running"] == before["running"]


def test_a_thousand_hostile_payloads_leave_the_match_playing_and_publishing(served):
    _, client = served
    client.cmd({"op": "resume"})
    rng = random.Random(0)
    pieces = ['{"op": "seek", "t": ', '{"op": "set", "params": {"', "[", "{", '"', "null", "1e308",
              "-0", "true", '{"op": "step", "seconds": 99}', "\\u0000", "NaN", "}", "]", ":"]  # fmt: skip
    replies = 0
    for _ in range(1000):
        kind = rng.random()
        if kind < 0.4:
            payload = "".join(rng.choice(pieces) for _ in range(rng.randint(1, 8)))
        elif kind < 0.7:
            payload = bytes(rng.getrandbits(8) for _ in range(rng.randint(0, 64)))
        else:
            payload = json.dumps({"op": rng.choice(["set", "seek", "reset", "x", 3, None]),
                                  "params": {"gravity": rng.choice([1, "no", None])},
                                  "t": rng.choice([-1e9, "1", [], {}])})  # fmt: skip
        reply = json.loads(client.get(client.keys.cmd, payload))
        replies += 1
        assert reply["ok"] is False and reply["error"]
    assert replies == 1000
    game = client.game()
    assert game["running"] is True and game["params"]["gravity"] is True
    with client.lock:
        start = len(client.states)
    time.sleep(1.0)
    with client.lock:
        fresh = client.states[start:]
    assert len(fresh) >= 45 and fresh[-1][1].time > game["time"]


def test_scene_describes_every_body_and_its_meshes_come_as_bytes(served):
    _, client = served
    scene = json.loads(client.get(client.keys.scene))
    names = [b["name"] for b in scene["bodies"]]
    assert "ball" in names and "robot2/paddle" in names and "net" in names
    teams = {b["name"].split("/")[0]: b["team"] for b in scene["bodies"] if b["team"]}
    assert teams == {"robot0": "red", "robot1": "blue", "robot2": "blue", "robot3": "red"}
    mesh = next(g for b in scene["bodies"] for g in b["geoms"] if g["type"] == "mesh")
    data = client.get(client.keys.mesh(mesh["visual_mesh"]))
    name = mesh["visual_mesh"].split("/", 1)[1]
    assert data == (panda_description_dir() / name).read_bytes()
    replies = list(client.session.get(client.keys.mesh("panda_description/secret.txt"), timeout=5))
    assert len(replies) == 1 and b"unknown mesh" in replies[0].ok.payload.to_bytes()


def test_sigint_stops_the_match_within_a_second_and_its_liveliness_ends():
    port, match_id = _free_port(), f"stop-{os.getpid()}"
    proc = _start_match(port, match_id, "--paused")
    client = None
    try:
        client = _connect(proc, port, match_id)
        alive = list(client.session.liveliness().get(client.keys.alive, timeout=2))
        assert len(alive) == 1
        start = time.monotonic()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=5) == 0
        assert time.monotonic() - start < 1.0
        time.sleep(0.2)
        assert not list(client.session.liveliness().get(client.keys.alive, timeout=1))
    finally:
        if proc.poll() is None:
            proc.kill()
        if client is not None:
            client.close()


def test_a_taken_port_is_a_one_line_error():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        proc = _start_match(port, "taken")
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert err.strip().splitlines()[-1].startswith("spikeball match: cannot listen on")
    assert "the port is taken" in err


def test_zenoh_wire_package_imports_neither_the_match_nor_the_engines():
    code = "import sys, server.wire; print(sorted(m for m in sys.modules if m.split('.')[0] in " \
           "('mujoco', 'pinocchio', 'sim', 'control') or m == 'server.match'))"  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         cwd=Path(__file__).parent.parent)  # fmt: skip
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stdout + out.stderr
    assert zenoh is not None


def test_watch_prints_game_states_events_and_the_pose_rate_as_json_lines(served):
    _, client = served
    client.cmd({"op": "resume"})
    endpoint = client.session.info.links()[0].dst if client.session.info.links() else None
    port = str(endpoint).rsplit(":", 1)[-1] if endpoint else None
    assert port
    out = subprocess.run(
        [sys.executable, "-m", "server", "watch", "--match-id", client.keys.match_id,
         "--connect", f"tcp/127.0.0.1:{port}", "--json", "--seconds", "2.5"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    kinds = {line["kind"] for line in lines}
    assert {"game", "rate"} <= kinds
    rates = [line["state_per_s"].get(client.keys.match_id, 0) for line in lines
             if line["kind"] == "rate"]  # fmt: skip
    assert max(rates) > 40


def test_two_matches_and_a_subscriber_meet_only_through_a_router():
    router_port = _free_port()
    router = subprocess.Popen(
        [sys.executable, "-m", "server", "router", "--listen", f"tcp/127.0.0.1:{router_port}"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    via = ("--connect", f"tcp/127.0.0.1:{router_port}")
    ids = (f"ra-{os.getpid()}", f"rb-{os.getpid()}")
    matches = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "server",
                "match",
                "--match-id",
                match_id,
                "--listen",
                *via,
                "--mode",
                "client",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        for match_id in ids
    ]
    session = None
    try:
        time.sleep(0.5)
        session = open_session(
            ZenohConfig(mode="client", connect=(f"tcp/127.0.0.1:{router_port}",))
        )
        seen: dict[str, dict] = {}
        sub = session.declare_subscriber(
            "spikeball/*/game",
            lambda s: seen.__setitem__(str(s.key_expr).split("/")[1], json.loads(s.payload.to_bytes())),
        )  # fmt: skip
        deadline = time.monotonic() + 40
        while set(seen) != set(ids) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert set(seen) == set(ids), f"saw {sorted(seen)}"
        reply = list(session.get(MatchKeys(ids[0]).cmd, payload='{"op": "pause"}', timeout=5))
        assert json.loads(reply[0].ok.payload.to_bytes())["game"]["running"] is False
        time.sleep(1.5)
        assert seen[ids[0]]["running"] is False and seen[ids[1]]["running"] is True
        sub.undeclare()
    finally:
        if session is not None:
            session.close()
        for proc in (*matches, router):
            proc.send_signal(signal.SIGINT)
        for proc in (*matches, router):
            assert proc.wait(timeout=10) == 0, proc.stderr.read() if proc.stderr else ""


_STUCK = """
import sys, time, zenoh
from server.wire import MatchKeys, ZenohConfig, open_session
keys = MatchKeys(sys.argv[2])
with open_session(ZenohConfig(connect=(sys.argv[1],))) as s:
    subs = [s.declare_subscriber(k, zenoh.handlers.FifoChannel(1)) for k in (keys.state, keys.events, keys.game)]
    print("subscribed", flush=True)
    time.sleep(3600)  # Never reads: its one-message queues stay full.
"""


def test_a_subscriber_that_stops_reading_never_slows_the_match():
    port, match_id = _free_port(), f"stuck-{os.getpid()}"
    proc = _start_match(port, match_id, "--rate", "1000")  # 1.1 MB/s of poses to choke on.
    client = stuck = None
    try:
        client = _connect(proc, port, match_id)
        stuck = subprocess.Popen(
            [sys.executable, "-c", _STUCK, f"tcp/127.0.0.1:{port}", match_id],
            stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        assert stuck.stdout is not None and stuck.stdout.readline().strip() == "subscribed"
        time.sleep(4.0)
        wall0, game0 = time.monotonic(), client.game()["time"]
        with client.lock:
            start = len(client.states)
        time.sleep(4.0)
        wall, sim = time.monotonic() - wall0, client.game()["time"] - game0
        with client.lock:
            received = len(client.states) - start
        assert sim / wall > 0.9, f"the match slowed to {sim / wall:.2f}x real time"
        assert received / wall > 500, f"{received / wall:.1f} state messages/s"
        assert stuck.poll() is None
    finally:
        for p in (stuck, proc):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait(timeout=10)
        if client is not None:
            client.close()


def test_a_finished_match_keeps_answering_and_start_begins_a_new_one():
    port, match_id = _free_port(), f"over-{os.getpid()}"
    proc = _start_match(port, match_id, "--points-to-win", "1", "--realtime-factor", "0",
                        "--seed", "4")  # fmt: skip
    client = None
    try:
        client = _connect(proc, port, match_id)
        client.wait(lambda: client.game()["finished"], timeout=60)
        over = client.game()
        assert over["running"] is False and max(over["score"]) >= 2
        time.sleep(0.3)
        assert client.game()["time"] == over["time"]  # Over: sim time stands still.
        started = client.cmd({"op": "start"})["game"]
        assert started["finished"] is False and started["seed"] == 5 and started["running"]
        assert started["time"] < over["time"]
        reset = client.cmd({"op": "reset", "seed": 9})["game"]
        assert reset["seed"] == 9 and reset["score"] == [0, 0]
    finally:
        if client is not None:
            client.close()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=10)
