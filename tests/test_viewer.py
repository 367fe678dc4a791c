"""The viewer process: knows only Zenoh, serves its page on loopback, refuses a taken port."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_view_serves_the_page_of_a_live_match_on_loopback():
    zport, wport, match_id = _free_port(), _free_port(), f"view-{os.getpid()}"
    match = subprocess.Popen(
        [sys.executable, "-m", "server", "match", "--listen", f"tcp/127.0.0.1:{zport}",
         "--match-id", match_id, "--paused"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    view = None
    try:
        time.sleep(2.0)
        view = subprocess.Popen(
            [sys.executable, "-m", "server", "view", "--connect", f"tcp/127.0.0.1:{zport}",
             "--match-id", match_id, "--port", str(wport)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        assert view.stdout is not None
        deadline = time.monotonic() + 60
        line = ""
        while "open http" not in line and time.monotonic() < deadline and view.poll() is None:
            line = view.stdout.readline()
        assert line.strip() == f"open http://127.0.0.1:{wport}", line
        with urllib.request.urlopen(f"http://127.0.0.1:{wport}", timeout=10) as page:
            assert page.status == 200 and b"<html" in page.read().lower()
        view.send_signal(signal.SIGINT)
        assert view.wait(timeout=10) == 0
    finally:
        for proc in (view, match):
            if proc is not None and proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                proc.wait(timeout=10)


def test_view_refuses_a_taken_port_in_one_line():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        out = subprocess.run(
            [sys.executable, "-m", "server", "view", "--port", str(port)],
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
    assert out.returncode == 2
    assert (
        out.stderr.strip()
        .splitlines()[-1]
        .startswith(f"spikeball view: cannot serve on 127.0.0.1:{port}")
    )


def _assert_nobody_listens(port: int) -> None:
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # TIME_WAIT is fine.
        s.bind(("127.0.0.1", port))


def _serve(zport: int, wport: int, match_id: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "server", "serve", "--listen", f"tcp/127.0.0.1:{zport}",
         "--match-id", match_id, "--port", str(wport)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def test_serve_starts_a_match_and_a_viewer_prints_the_url_and_stops_both():
    zport, wport, match_id = _free_port(), _free_port(), f"serve-{os.getpid()}"
    serve = _serve(zport, wport, match_id)
    try:
        assert serve.stdout is not None
        line = serve.stdout.readline().strip()
        assert line == f"open http://127.0.0.1:{wport}", (
            serve.stderr.read() if serve.poll() is not None and serve.stderr else line
        )
        with urllib.request.urlopen(f"http://127.0.0.1:{wport}", timeout=10) as page:
            assert page.status == 200
        start = time.monotonic()
        serve.send_signal(signal.SIGINT)
        assert serve.wait(timeout=20) == 0
        assert time.monotonic() - start < 10
        for port in (wport, zport):  # Both children are gone: nobody listens there any more.
            _assert_nobody_listens(port)
    finally:
        if serve.poll() is None:
            serve.kill()


def test_serve_stops_the_match_when_the_viewer_cannot_start_and_says_which():
    zport, match_id = _free_port(), f"serve-taken-{os.getpid()}"
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        serve = _serve(zport, taken.getsockname()[1], match_id)
        _, err = serve.communicate(timeout=60)
    assert serve.returncode == 1
    assert "cannot serve on 127.0.0.1" in err
    assert "the viewer process ended (exit 2); stopping the match" in err
    _assert_nobody_listens(zport)  # The match is gone too.
