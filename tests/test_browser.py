"""The viewer in a real headless Chromium (Playwright, the system's browser): it draws the arena
in the team colours and its controls steer the match, as seen on the Zenoh ``game`` stream."""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from server.wire import MatchKeys, ZenohConfig, open_session

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"]
SHOT = Path(__file__).resolve().parent.parent / "web_assets" / "viewer.png"

if CHROMIUM is None:
    if os.environ.get("CI"):
        raise RuntimeError("CI is set but no Chromium is installed (apt-get install chromium)")
    pytest.skip("no Chromium on this machine (apt-get install chromium)", allow_module_level=True)

sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def served():
    """`spikeball serve` on free ports, a Zenoh client of its match, and a browser page on it."""
    zport, wport, match_id = _free_port(), _free_port(), f"browser-{os.getpid()}"
    serve = subprocess.Popen(
        [sys.executable, "-m", "server", "serve", "--listen", f"tcp/127.0.0.1:{zport}",
         "--match-id", match_id, "--port", str(wport)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    session = None
    try:
        assert serve.stdout is not None
        url = serve.stdout.readline().strip().removeprefix("open ")
        assert url == f"http://127.0.0.1:{wport}"
        session = open_session(ZenohConfig(connect=(f"tcp/127.0.0.1:{zport}",)))
        keys = MatchKeys(match_id)

        def game() -> dict:
            for reply in session.get(keys.game, timeout=5):
                return json.loads(reply.ok.payload.to_bytes())
            raise AssertionError("no game state")

        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(url)
            yield page, game
            browser.close()
    finally:
        if session is not None:
            session.close()
        serve.send_signal(signal.SIGINT)
        serve.wait(timeout=20)


def _click(locator) -> None:
    """A click delivered as a DOM event: with software WebGL the page's main thread is busy
    drawing, and Playwright's pointer click can wait on it for longer than its timeout."""
    locator.dispatch_event("click", timeout=60_000)


def _pixels(page) -> np.ndarray:
    """The 3D view of the page (left of the control panel) as RGB integers."""
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)
    return img[:, :900]


def _team_pixels(img: np.ndarray) -> tuple[int, int]:
    """Pixels of the red team's colour and of the blue team's (shaded by the lighting)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    red = (r > 140) & (g < 90) & (b < 90)
    blue = (b > 150) & (r < 90) & (g > 60) & (g < 190)
    return int(red.sum()), int(blue.sum())


def test_the_page_draws_the_arena_with_both_team_colours(served):
    page, _ = served
    deadline = time.monotonic() + 90  # Software WebGL takes a while to load the meshes.
    img = _pixels(page)
    while time.monotonic() < deadline:
        img = _pixels(page)
        if min(_team_pixels(img)) > 40:
            break
        time.sleep(2.0)
    assert img.std() > 10, "the page is blank"
    red, blue = _team_pixels(img)
    assert red > 40 and blue > 40, f"team colours: {red} red and {blue} blue pixels"
    if os.environ.get("SPIKEBALL_SCREENSHOT"):  # The README's picture (the canvas fades in).
        time.sleep(15.0)
        SHOT.write_bytes(page.screenshot())


def test_clicking_pause_stops_sim_time_on_the_game_stream(served):
    page, game = served
    assert game()["running"]
    _click(page.get_by_role("button", name="Pause"))
    deadline = time.monotonic() + 30
    while game()["running"] and time.monotonic() < deadline:
        time.sleep(0.1)
    t = game()["time"]
    time.sleep(0.5)
    assert not game()["running"] and game()["time"] == t
    _click(page.get_by_role("button", name="Resume"))
    deadline = time.monotonic() + 30
    while not game()["running"] and time.monotonic() < deadline:
        time.sleep(0.1)
    assert game()["running"]


def test_unticking_gravity_changes_the_matchs_parameters(served):
    page, game = served
    assert game()["params"]["gravity"] is True
    _click(page.get_by_label("Gravity"))
    deadline = time.monotonic() + 30
    while game()["params"]["gravity"] and time.monotonic() < deadline:
        time.sleep(0.1)
    assert game()["params"]["gravity"] is False
