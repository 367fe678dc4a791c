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
