"""The browser viewer (viser), in its own process; it knows only `server.wire`."""
