"""`dapf serve`'s options for serving a room (keys, cap, idle time, presenting): parsed and checked
here with the standard library only, so `dapf --help` stays instant."""

from __future__ import annotations

import argparse
import re


def add_room_arguments(serve_cmd: argparse.ArgumentParser) -> None:
    serve_cmd.add_argument("--token", default=None,
                           help="the key a browser needs (default: $DAPF_TOKEN, else a random one when not on loopback)")
    serve_cmd.add_argument("--no-token", action="store_true", help="serve a non-loopback address without any key (warned)")
    serve_cmd.add_argument("--require-token", action="store_true", help="ask for a key on loopback too")
    serve_cmd.add_argument("--max-sessions", type=int, default=60, help="browser tabs served at once")
    serve_cmd.add_argument("--idle-minutes", type=float, default=30.0, help="a tab that sends nothing this long is closed")
    serve_cmd.add_argument("--present", action="store_true",
                           help="the full-key tab presents; a follow link (and its QR code) lets others watch it read-only")


def room_problem(args: argparse.Namespace, token: str | None) -> str | None:
    """One line naming the option and what is wrong with it, or None. `token`: --token or $DAPF_TOKEN."""
    if args.max_sessions < 1:
        return f"--max-sessions: must be at least 1, got {args.max_sessions}"
    if not args.idle_minutes > 0:
        return f"--idle-minutes: must be a positive number of minutes, got {args.idle_minutes}"
    if args.no_token and (args.token or args.require_token):
        return "--no-token: cannot be combined with --token or --require-token"
    if token is not None and not re.fullmatch(r"[A-Za-z0-9._~-]{1,200}", token):
        return "--token: use 1 to 200 letters, digits or . _ ~ - (it goes in a URL and a cookie)"
    return None
