"""Orchestration and I/O: the match loop, Zenoh wire, viser viewer, command line."""
