"""Hit-success bookkeeping: did each attempt touch the ball and do what its intent planned?"""

from __future__ import annotations

import math


class AttemptLog:
    """Open attempts of the rally and their results.

    An attempt succeeds when its robot touches the ball and the next contact is what the intent
    planned: the net inside the rim (spike, serve) or the partner's touch (pass). A ball no robot
    can reach is no attempt.
    """

    def __init__(self, rim_inner: float) -> None:
        self.rim_inner = rim_inner
        """Radius inside which a net contact counts as on the net [m]."""
        self.open: list[dict] = []
        """Attempts not resolved yet (each the ``attempt`` event plus ``touched``)."""

    def update_started(self, events: list[dict]) -> None:
        """Open the ``attempt`` events among `events`."""
        for event in events:
            if event["type"] == "attempt":
                # A re-plan supersedes the attempts whose robot has not touched the ball yet.
                self.open = [a for a in self.open if a["touched"]]
                self.open.append(dict(event, touched=False))

    def update(self, game_events: list[dict], now: float, out: list[dict]) -> None:
        """Resolve attempts on the contacts in `game_events`; label touches with their intent."""
        for event in game_events:
            kind = event["type"]
            if kind not in ("touch", "net", "rim", "ground"):
                continue
            for attempt in list(self.open):
                if attempt["touched"]:
                    self._finish(attempt, event, now, out)
                elif kind == "touch" and event["robot"] == attempt["robot"]:
                    attempt["touched"] = True
                    event["intent"], event["target"] = attempt["intent"], attempt["target"]

    def update_rally_over(self, now: float, out: list[dict]) -> None:
        """The point ended: every open attempt failed."""
        for attempt in list(self.open):
            self._finish(attempt, None, now, out)

    def _finish(self, attempt: dict, next_event: dict | None, now: float, out: list[dict]) -> None:
        self.open.remove(attempt)
        ok = False
        if attempt["touched"] and next_event is not None:
            if attempt["intent"] in ("spike", "serve"):
                on_net = math.hypot(*next_event["pos"][:2]) < self.rim_inner
                ok = next_event["type"] == "net" and on_net
            else:
                ok = next_event["type"] == "touch" and next_event["robot"] == 3 - attempt["robot"]
        out.append({"type": "attempt_result", "time": now, "robot": attempt["robot"],
                    "intent": attempt["intent"], "touched": attempt["touched"], "success": ok})  # fmt: skip
