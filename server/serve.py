"""``spikeball serve``: a match process and a viewer process; Ctrl-C (or either dying) stops both."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from dataclasses import dataclass, fields

from server.serve_match import ServeMatch
from sim.config import check_count

_MATCH_FIELDS = {f.name for f in fields(ServeMatch)}


@dataclass(frozen=True, kw_only=True)
class Serve(ServeMatch):
    """Play a match and watch it in the browser: starts `spikeball match` and `spikeball view`."""

    host: str = "127.0.0.1"
    """Interface the viewer's web server binds."""
    port: int = 8080
    """Viewer web server port."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        super().check()
        check_count("port", self.port, 1, 65535)
        if not self.listen:
            raise ValueError("`listen` needs an endpoint: the viewer connects to it")

    def match_args(self) -> list[str]:
        """argv of the match process."""
        args: list[str] = []
        for name in sorted(_MATCH_FIELDS):
            value = getattr(self, name)
            flag = "--" + name.replace("_", "-")
            if isinstance(value, bool):
                args.append(flag if value else "--no-" + name.replace("_", "-"))
            elif isinstance(value, tuple):
                if name == "connect":
                    for v in value:
                        args += [flag, v]
                else:
                    args += [flag, *value]
            else:
                args += [flag, str(value)]
        return args


def run_serve(cmd: Serve) -> int:
    """Start both processes, print the URL, stop both on Ctrl-C or when one ends."""
    python = [sys.executable, "-m", "server"]
    match = subprocess.Popen([*python, "match", *cmd.match_args()])
    view = subprocess.Popen(
        [*python, "view", "--connect", cmd.listen[0], "--match-id", cmd.match_id,
         "--host", cmd.host, "--port", str(cmd.port)],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    stop = {"now": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(now=True))
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    code = 0
    try:
        assert view.stdout is not None
        for line in view.stdout:  # Up to "open http://..." once the viewer is serving.
            if line.startswith("open http"):
                print(line.strip(), flush=True)
                break
        while not stop["now"]:
            if match.poll() is not None:
                print(f"spikeball serve: the match process ended (exit {match.returncode}); "
                      "stopping the viewer", file=sys.stderr)  # fmt: skip
                code = 1
                break
            if view.poll() is not None:
                print(f"spikeball serve: the viewer process ended (exit {view.returncode}); "
                      "stopping the match", file=sys.stderr)  # fmt: skip
                code = 1
                break
            time.sleep(0.1)
    finally:
        for proc in (view, match):
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in (view, match):
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
    return code
