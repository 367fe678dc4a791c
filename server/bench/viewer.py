"""``spikeball bench viewer``: what several browsers get from one viewer, and what it costs.

A match (real time) and a viewer run in two processes on loopback, as `spikeball serve` starts
them; N pages of headless Chromium (Playwright, the system's browser) open the viewer. Each page
counts the scene updates that reach it: every batch of messages from viser's websocket (its web
worker) that moves the arena, and the same batches once the page's main thread has taken them.
The viewer reports, in its page, the delay from a pose being published by the match (the send
time in the state message) to its frame being flushed to the browsers. The viewer process's CPU
time over the measured window comes from ``/proc``.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import threading
import time
from dataclasses import dataclass

from server.wire.session import free_port
from sim.config import check_count, check_range

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"]
"""How the system's Chromium is started (no GPU, no sandbox, no background traffic)."""

WORKER_COUNTER = """
() => {
  if (self.__spikeball) return;
  self.__spikeball = {arrived: []};
  const post = self.postMessage.bind(self);
  self.postMessage = (data, transfer) => {
    if (data && data.type === 'message_batch' && data.messages.some(
        m => m.type === 'SceneNodeUpdateMessage' && m.name.startsWith('/arena/')))
      self.__spikeball.arrived.push(Date.now() / 1000);
    return post(data, transfer);
  };
}
"""
"""Counts, in viser's websocket worker, each message batch that moves the arena."""

PAGE_COUNTER = """
(() => {
  const Base = window.Worker;
  window.__spikeball = {handled: []};
  window.Worker = class extends Base {
    constructor(...args) {
      super(...args);
      this.addEventListener('message', (e) => {
        const d = e.data;
        if (d && d.type === 'message_batch' && d.messages.some(
            m => m.type === 'SceneNodeUpdateMessage' && m.name.startsWith('/arena/')))
          window.__spikeball.handled.push(Date.now() / 1000);
      });
    }
  };
})();
"""
"""Counts the same batches as they reach the page's main thread (an init script)."""

_OUT_OF_SIGHT_CSS = (
    'div[style*="z-index: 0"]:has(> div > div > canvas) '
    "{ transform: translateY(-300vh) !important; }"
)
_OUT_OF_SIGHT_ID = "spikeball-out-of-sight"

OUT_OF_SIGHT = f"""
(() => {{
  const style = document.createElement('style');
  style.id = '{_OUT_OF_SIGHT_ID}';
  style.textContent = {json.dumps(_OUT_OF_SIGHT_CSS)};
  document.addEventListener('DOMContentLoaded', () => document.head.appendChild(style));
}})();
"""
"""Moves the page's 3D view out of sight from the start (an init script): viser then skips drawing
it, while the page still takes every message and shows the panel. Software WebGL draws each
visible page on the CPU, where a first draw of the arena can take a minute."""

_SET_DRAWN = f"""
(drawn) => {{
  const style = document.getElementById('{_OUT_OF_SIGHT_ID}');
  if (drawn) {{
    if (style) style.remove();
  }} else if (!style) {{
    const added = document.createElement('style');
    added.id = '{_OUT_OF_SIGHT_ID}';
    added.textContent = {json.dumps(_OUT_OF_SIGHT_CSS)};
    document.head.appendChild(added);
  }}
}}
"""


def set_drawn(page, drawn: bool) -> None:
    """Move an open page's 3D view out of sight (`drawn` false, as `OUT_OF_SIGHT` does from the
    start) or back into sight."""
    page.evaluate(_SET_DRAWN, drawn)


def find_chromium() -> str | None:
    """The system's Chromium, if installed."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def open_counted_page(browser, url: str, *, viewport=(1280, 800), draw: bool = True):
    """A page on `url` whose scene updates are counted (see `count_updates`); with `draw` off,
    its 3D view is out of sight (`OUT_OF_SIGHT`)."""
    page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
    page.set_default_timeout(120_000)  # Software WebGL can keep the main thread busy for long.
    page.add_init_script(PAGE_COUNTER)
    if not draw:
        page.add_init_script(OUT_OF_SIGHT)
    page.goto(url)
    deadline = time.monotonic() + 60
    while not page.workers and time.monotonic() < deadline:
        page.wait_for_timeout(100)
    for worker in page.workers:
        worker.evaluate(WORKER_COUNTER)
    return page


def count_updates(page, since: float, until: float) -> tuple[int, int]:
    """Scene updates that arrived in the page's worker and reached its main thread between Unix
    times `since` and `until` [s]."""
    arrived = []
    for worker in page.workers:  # A worker started after the page opened gets its counter now.
        worker.evaluate(WORKER_COUNTER)
        arrived += worker.evaluate("self.__spikeball.arrived.slice()")
    handled = page.evaluate("window.__spikeball.handled.slice()")
    inside = lambda ts: sum(since <= t <= until for t in ts)  # noqa: E731
    return inside(arrived), inside(handled)


_STATS = re.compile(r"([\d.]+) scene updates/s · publish → sent ([\d.]+) ms median \(([\d.]+) ms")


def parse_viewer_stats(line: str) -> tuple[float, float, float] | None:
    """The viewer's figures in one of its ``--stats-every`` lines: updates/s, median and p95
    delay [ms]."""
    match = _STATS.search(line)
    return tuple(float(x) for x in match.groups()) if match else None  # type: ignore[return-value]


def _collect(stream, readings: list[tuple[float, tuple[float, float, float]]]) -> None:
    for line in stream:
        stats = parse_viewer_stats(line)
        if stats is not None:
            readings.append((time.time(), stats))


@dataclass(frozen=True, kw_only=True)
class BenchViewer:
    """Scene updates per second reaching each of N browsers, publish-to-sent delay, viewer CPU."""

    browsers: int = 3
    """Headless Chromium pages open at once."""
    seconds: float = 20.0
    """Measured wall time [s], after every page has received updates for 3 s."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_count("browsers", self.browsers, 1, 8)
        check_range("seconds", self.seconds, 2.0, 600.0)


def _cpu_seconds(pid: int) -> float:
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_bench_viewer(cmd: BenchViewer) -> int:
    """Start a match, a viewer and the pages; measure; print figures and one JSON line."""
    chromium = find_chromium()
    if chromium is None:
        print("spikeball bench viewer: no Chromium (apt-get install chromium)", file=sys.stderr)
        return 2
    from playwright.sync_api import sync_playwright

    zport, wport, match_id = free_port(), free_port(), f"bench-viewer-{os.getpid()}"
    endpoint = f"tcp/127.0.0.1:{zport}"
    python = [sys.executable, "-m", "server"]
    match = subprocess.Popen([*python, "match", "--listen", endpoint, "--match-id", match_id,
                              "--points-to-win", "99"], stdout=subprocess.DEVNULL)  # fmt: skip
    view = subprocess.Popen([*python, "view", "--connect", endpoint, "--match-id", match_id,
                             "--port", str(wport), "--stats-every", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    lines: list[tuple[float, tuple[float, float, float]]] = []
    threading.Thread(target=_collect, args=(view.stderr, lines), daemon=True).start()
    try:
        assert view.stdout is not None
        for line in view.stdout:
            if line.startswith("open http"):
                break
        url = f"http://127.0.0.1:{wport}"
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
            pages = [open_counted_page(browser, url) for _ in range(cmd.browsers)]
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                now = time.time()
                if all(count_updates(pg, now - 3.0, now)[0] > 30 for pg in pages):
                    break
                time.sleep(1.0)
            t0, c0 = time.time(), _cpu_seconds(view.pid)
            time.sleep(cmd.seconds)
            t1, c1 = time.time(), _cpu_seconds(view.pid)
            counts = [count_updates(pg, t0, t1) for pg in pages]
            browser.close()
    finally:
        for proc in (view, match):
            proc.send_signal(2)
        for proc in (view, match):
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()
    span = t1 - t0
    readings = [r for t, r in lines if t0 + 5.0 <= t <= t1 + 0.5]  # Each covers the last 5 s.
    arrived = [a / span for a, _ in counts]
    handled = [h / span for _, h in counts]
    result = {
        "browsers": cmd.browsers,
        "seconds": round(span, 2),
        "updates_per_s_arrived": [round(x, 1) for x in arrived],
        "updates_per_s_handled": [round(x, 1) for x in handled],
        "min_updates_per_s_arrived": round(min(arrived), 1),
        "viewer_updates_per_s": round(statistics.median(r[0] for r in readings), 1) if readings else None,
        "delay_ms_median": round(statistics.median(r[1] for r in readings), 2) if readings else None,
        "delay_ms_p95": round(statistics.median(r[2] for r in readings), 2) if readings else None,
        "viewer_cpu_cores": round((c1 - c0) / span, 3),
        "load_average": round(os.getloadavg()[0], 2),
    }  # fmt: skip
    print(f"{cmd.browsers} browsers for {span:.1f} s: scene updates/s arrived in each page "
          f"{result['updates_per_s_arrived']}, handled by its main thread "
          f"{result['updates_per_s_handled']}")  # fmt: skip
    print(f"viewer: {result['viewer_updates_per_s']} updates/s, publish → sent median "
          f"{result['delay_ms_median']} ms (p95 {result['delay_ms_p95']} ms), CPU "
          f"{result['viewer_cpu_cores']} of a core; load average {result['load_average']}")  # fmt: skip
    print(json.dumps(result))
    return 0
