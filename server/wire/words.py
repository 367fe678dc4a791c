"""Match events (their JSON form) and game states in words, for people."""

from __future__ import annotations

from typing import Any

_TEAM = {0: "red", 1: "blue", 2: "blue", 3: "red"}
_VERB = {"serve": "serves", "pass": "passes", "spike": "spikes", None: "touches"}


def _who(robot: Any) -> str:
    return f"{_TEAM.get(robot, '?')} {robot}"


def describe_event(event: dict[str, Any]) -> str | None:
    """`event` in words ("blue 2 spikes", "point red (ground) 7-5"); ``None`` for events that
    people need not read (attempts, their results, bare contacts)."""
    kind = event.get("type")
    if kind == "serve":
        return f"{_who(event['server'])} serves to {_who(event['receiver'])}" + (
            " (second serve)" if event.get("attempt") == 2 else ""
        )
    if kind == "touch":
        intent = event.get("intent")
        if event.get("touch") == 1 and intent == "spike":
            return f"{_who(event['robot'])} returns"
        return f"{_who(event['robot'])} {_VERB.get(intent, 'touches')}"
    if kind == "fault":
        return f"fault {event['team']} ({event['reason']})"
    if kind == "point":
        red, blue = event["score"]
        return f"point {event['team']} ({event['reason']}) {red}-{blue}"
    if kind == "game_over":
        red, blue = event["score"]
        return f"game over: {event['winner']} wins {red}-{blue}"
    if kind == "param_change":
        return f"{event['name']} {event['old']} -> {event['new']}"
    if kind == "rally_voided":
        return f"rally voided ({event['reason']})"
    return None


def describe_game(game: dict[str, Any]) -> str:
    """A one-line scoreboard of a ``game`` message."""
    red, blue = game["score"]
    state = "running" if game["running"] else "finished" if game["finished"] else "paused"
    return (
        f"[{game['match_id']}] t={game['time']:.2f} s {state} game {game['game']}: "
        f"red {red} - blue {blue} | serve {_who(game['server'])} -> {_who(game['receiver'])} | "
        f"{game['possession']} has the ball ({game['touches']} touches) | {game['phase']}"
    )
