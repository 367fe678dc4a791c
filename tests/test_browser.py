"""The viewer in a real headless Chromium (Playwright, the system's browser): it draws the arena
in the team colours, the ball moves while the match runs and not while paused, and its controls,
hotkeys and timeline steer the match, as seen on the Zenoh ``game`` stream; three pages at once
see one game."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest
from pages import (
    GameClient,
    click,
    free_port,
    launch,
    pixels,
    press,
    require_chromium,
    screenshot,
    start,
    stop,
    team_pixels,
    toggle,
    wait_for_url,
    wait_until_drawn,
    yellow,
)  # fmt: skip

from server.bench.viewer import count_updates, open_counted_page, set_drawn

require_chromium()
from playwright.sync_api import sync_playwright  # noqa: E402

SHOT = Path(__file__).resolve().parent.parent / "web_assets" / "viewer.png"


@pytest.fixture(scope="module")
def served():
    """`spikeball serve` on free ports, a Zenoh client of its match, and a browser page on it."""
    zport, wport, match_id = free_port(), free_port(), f"browser-{os.getpid()}"
    endpoint = f"tcp/127.0.0.1:{zport}"
    # Games enough for the whole module: one game to 21 can end within 3 minutes.
    serve = start("serve", "--listen", endpoint, "--match-id", match_id, "--port", str(wport),
                  "--games", "100")  # fmt: skip
    game = None
    try:
        url = wait_for_url(serve)
        assert url == f"http://127.0.0.1:{wport}"
        game = GameClient(endpoint, match_id)
        with sync_playwright() as p:
            browser = launch(p)
            page = open_counted_page(browser, url)
            wait_until_drawn(page)  # The page has the scene and the panel.
            yield browser, page, game, url
            browser.close()
    finally:
        if game is not None:
            game.close()
        stop(serve)


def test_the_page_draws_the_arena_with_both_team_colours(served):
    _, page, _, _ = served
    img = wait_until_drawn(page)
    assert img.std() > 10, "the page is blank"
    red, blue = team_pixels(img)
    assert red > 40 and blue > 40, f"team colours: {red} red and {blue} blue pixels"
    if os.environ.get("SPIKEBALL_SCREENSHOT"):  # The README's picture (the canvas fades in).
        time.sleep(15.0)
        SHOT.write_bytes(screenshot(page))


def _ball_moved(page, seconds: float = 1.5) -> bool:
    """Whether the yellow pixels (the ball; the rim never moves) differ between two screenshots."""
    first = yellow(pixels(page))
    time.sleep(seconds)
    return int((first != yellow(pixels(page))).sum()) > 10


def test_the_ball_moves_while_running_and_not_while_paused(served):
    _, page, game, _ = served
    game.wait(lambda g: g["running"])
    assert any(_ball_moved(page) for _ in range(8)), "the ball never moved while running"
    click(page.get_by_role("button", name="Pause"))
    game.wait(lambda g: not g["running"])
    time.sleep(1.0)  # The last frames reach the page.
    assert not _ball_moved(page), "the ball moved while paused"
    click(page.get_by_role("button", name="Resume"))
    game.wait(lambda g: g["running"])


def test_clicking_pause_stops_sim_time_on_the_game_stream(served):
    _, page, game, _ = served
    assert game()["running"]
    click(page.get_by_role("button", name="Pause"))
    t = game.wait(lambda g: not g["running"])["time"]
    time.sleep(0.5)
    assert not game()["running"] and game()["time"] == t
    click(page.get_by_role("button", name="Resume"))
    game.wait(lambda g: g["running"])


def test_space_pauses_and_resumes_the_match(served):
    _, page, game, _ = served
    game.wait(lambda g: g["running"])
    press(page, "Space", game, lambda g: not g["running"])
    press(page, "Space", game, lambda g: g["running"])


def test_the_timeline_slider_and_the_arrow_keys_seek(served):
    _, page, game, _ = served
    game.wait(lambda g: g["time"] > 4.0)
    press(page, "Space", game, lambda g: not g["running"])  # Time stays where a seek puts it.
    page.get_by_role("slider").first.press("Home", timeout=60_000)  # The timeline, to its start.
    start = game.wait(lambda g: g["time"] < 0.5)["time"]
    page.evaluate("document.activeElement && document.activeElement.blur()")
    press(page, "ArrowRight", game, lambda g: abs(g["time"] - (start + 1.0)) < 1e-6)
    press(page, "ArrowLeft", game, lambda g: abs(g["time"] - start) < 1e-6)
    assert not game()["running"]
    press(page, "Space", game, lambda g: g["running"])


def test_unticking_gravity_changes_the_matchs_parameters(served):
    _, page, game, _ = served
    assert game()["params"]["gravity"] is True
    toggle(page.get_by_label("Gravity"), game, lambda g: g["params"]["gravity"] is False)


def test_three_pages_at_once_get_the_stream_and_see_one_game(served):
    browser, first, game, url = served
    # All three pages keep their 3D views out of sight (the drawing is the other tests' part):
    # software WebGL draws every visible page on the CPU, in the browser's one GPU process, and
    # on a slow 2-core machine a drawn page next to two new ones has left its main thread busy
    # for minutes. The pages still take every scene update (counted in their worker and on their
    # main thread) and show the panel.
    set_drawn(first, False)
    others = [open_counted_page(browser, url, viewport=(960, 600), draw=False) for _ in range(2)]
    try:
        for page in (first, *others):  # Out of sight, as asked.
            assert page.evaluate(_VIEW_BOTTOM) < 0
        game.wait(lambda g: g["running"])
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            now = time.time()
            counts = [count_updates(pg, now - 3.0, now)[0] for pg in (first, *others)]
            if min(counts) > 10:
                break
            time.sleep(1.0)
        pages = (first, *others)
        assert min(counts) > 10, (
            f"scene updates in the last 3 s of each page: {counts}; workers per page: "
            f"{[len(pg.workers) for pg in pages]}; updates its main thread took: "
            f"{[count_updates(pg, now - 3.0, now)[1] for pg in pages]}"
        )
        click(first.get_by_role("button", name="Pause"))
        game.wait(lambda g: not g["running"])
        for page in others:  # The pause made in the first page shows in the others.
            page.get_by_role("button", name="Resume").wait_for(timeout=180_000)
        click(first.get_by_role("button", name="Resume"))
        game.wait(lambda g: g["running"])
    finally:
        for page in others:
            page.close()
        set_drawn(first, True)
    assert np.isfinite(game()["time"])


_VIEW_BOTTOM = """() => {
  const view = document.querySelectorAll("canvas")[1].parentElement.parentElement.parentElement;
  return view.getBoundingClientRect().bottom;
}"""
"""Where the bottom of a page's 3D view is [px from the top of the window]."""
