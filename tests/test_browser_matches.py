"""The viewer with two matches on the network, in a real headless Chromium: the dropdown switches
between them, the page says when the match shown goes away and picks it up again when it comes
back, and the export button gives a ``.viser`` recording that plays offline in viser's player."""

from __future__ import annotations

import functools
import http.server
import os
import shutil
import threading
from pathlib import Path

import pytest
import viser
from pages import (
    GameClient,
    click,
    free_port,
    launch,
    require_chromium,
    start,
    stop,
    team_hues,
    wait_for_url,
    wait_until_drawn,
)

from server.bench.viewer import open_counted_page

require_chromium()
from playwright.sync_api import sync_playwright  # noqa: E402


def _match(endpoint: str, match_id: str):
    return start("match", "--listen", endpoint, "--match-id", match_id)


@pytest.fixture(scope="module")
def two_matches():
    """Matches `a` and `b` on their own ports, one viewer connected to both, a page on it."""
    ids = {name: f"{name}-{os.getpid()}" for name in ("a", "b")}
    endpoints = {name: f"tcp/127.0.0.1:{free_port()}" for name in ids}
    procs = {name: _match(endpoints[name], ids[name]) for name in ids}
    view = start("view", "--connect", *endpoints.values(), "--match-id", ids["a"],
                 "--port", str(free_port()))  # fmt: skip
    games = {}
    try:
        url = wait_for_url(view)
        games = {name: GameClient(endpoints[name], ids[name]) for name in ids}
        with sync_playwright() as p:
            browser = launch(p)
            page = open_counted_page(browser, url)
            wait_until_drawn(page)
            yield browser, page, ids, endpoints, procs, games
            browser.close()
    finally:
        for game in games.values():
            game.close()
        stop(view, *procs.values())


def test_the_dropdown_lists_both_matches_and_shows_the_one_picked(two_matches):
    _, page, ids, _, _, _ = two_matches
    page.get_by_text(f"match {ids['a']}").wait_for(timeout=60_000)
    click(page.get_by_label("Match"))
    click(page.get_by_role("option", name=ids["b"]))
    page.get_by_text(f"match {ids['b']}").wait_for(timeout=60_000)


def test_the_page_says_when_the_match_goes_away_and_picks_it_up_when_it_comes_back(two_matches):
    _, page, ids, endpoints, procs, games = two_matches
    page.get_by_text(f"match {ids['b']}").wait_for(timeout=60_000)
    stop(procs["b"])
    page.get_by_text("Match went away").wait_for(timeout=60_000)
    page.get_by_text("away: waiting for the match to come back").wait_for(timeout=60_000)
    procs["b"] = _match(endpoints["b"], ids["b"])
    page.get_by_text("Match is back").wait_for(timeout=90_000)
    games["b"].wait(lambda g: g["running"] and g["time"] > 1.0, seconds=60)
    page.get_by_text("running").first.wait_for(timeout=60_000)


def test_the_export_is_a_recording_that_plays_offline_in_vipers_player(two_matches, tmp_path):
    browser, page, _, _, _, _ = two_matches
    with page.expect_download(timeout=120_000) as download:
        click(page.get_by_role("button", name="Export last minutes (.viser)"))
    recording = tmp_path / "game.viser"
    download.value.save_as(recording)
    assert recording.stat().st_size > 10_000
    build = Path(viser.__file__).parent / "client" / "build"
    shutil.copytree(build, tmp_path / "player")
    shutil.copy(recording, tmp_path / "player" / "game.viser")
    handler = functools.partial(http.server.SimpleHTTPRequestHandler,
                                directory=str(tmp_path / "player"))  # fmt: skip
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    player = browser.new_page(viewport={"width": 1280, "height": 800})
    try:
        player.goto(f"http://127.0.0.1:{httpd.server_address[1]}/?playbackPath=game.viser")
        red, blue = team_hues(wait_until_drawn(player, count=team_hues))
        assert red > 40 and blue > 40, f"team colours in the player: {red} red, {blue} blue"
    finally:
        player.close()
        httpd.shutdown()
