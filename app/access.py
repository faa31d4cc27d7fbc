"""Who may use the server: the token, the follower key, the session cap and per-connection limits.

`Access` is the policy (plain data and pure checks on a request's path and headers). `Gate` puts
it in front of viser: every HTTP request and websocket handshake goes through `Gate.check` before
viser's own handler (viser.infra serves both on one `websockets` server; see vhook.py), and an
admitted connection's incoming messages go through a rate limiter. The keys are compared in
constant time and never logged; a browser carries its key from the page's `?token=` (or
`?follow=`) into its websocket by an HttpOnly cookie (viser's client drops the query string
when it opens the websocket), a script by the same query parameter on the handshake.
"""

from __future__ import annotations

import asyncio
import hmac
import html
import http
import logging
import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from http.cookies import CookieError, SimpleCookie
from typing import Any
from urllib.parse import parse_qs, urlsplit

from websockets.datastructures import Headers
from websockets.http11 import Request, Response

log = logging.getLogger("dapf.app")

FULL, FOLLOW = "full", "follow"  # what a key lets a connection do: anything, or follow the presenter


def new_key() -> str:
    """A cryptographically random key, safe in a URL."""
    return secrets.token_urlsafe(24)


def _same(given: str | None, key: str | None) -> bool:
    return given is not None and key is not None and hmac.compare_digest(given.encode(), key.encode())


@dataclass(frozen=True)
class Limits:
    """What one server admits: sessions at once, idle time, and each connection's message rates."""

    max_sessions: int = 60
    idle_seconds: float = 30 * 60.0
    events_per_second: float = 150.0  # a drag sends ~20-60 a second, plus camera moves
    event_burst: float = 300.0
    bytes_per_second: float = 2e6  # uploads are the only large messages
    byte_burst: float = 8e6


@dataclass(frozen=True)
class Access:
    """The keys: `token` (None: no token asked) gives full use, `follow_key` following only."""

    token: str | None = None
    follow_key: str | None = None

    def role(self, request: Request, cookie_name: str) -> str | None:
        """FULL, FOLLOW or None (refused), from the `token`/`follow` query parameter or the cookie.
        The Referer header is never looked at: a key must be in the request itself."""
        query = parse_qs(urlsplit(request.path).query)
        cookie = _cookie(request.headers.get("Cookie"), cookie_name)
        for given in (query.get("token", [None])[-1], query.get("follow", [None])[-1], cookie):
            if _same(given, self.token):
                return FULL
            if _same(given, self.follow_key):
                return FOLLOW
        return FULL if self.token is None else None

    def key_in_query(self, request: Request) -> str | None:
        """The valid key given as a query parameter (to be kept in the cookie), if any."""
        query = parse_qs(urlsplit(request.path).query)
        for given in (query.get("token", [None])[-1], query.get("follow", [None])[-1]):
            if _same(given, self.token) or _same(given, self.follow_key):
                return given
        return None


def _cookie(header: str | None, name: str) -> str | None:
    if not header:
        return None
    try:
        jar = SimpleCookie(header)
    except CookieError:
        return None
    morsel = jar.get(name)
    return morsel.value if morsel is not None else None


def _page(status: http.HTTPStatus, title: str, text: str) -> Response:
    body = (f"<!doctype html><meta charset='utf-8'><title>dapf: {html.escape(title)}</title>"
            f"<body style='font-family:sans-serif;max-width:40em;margin:4em auto'><h1>{html.escape(title)}</h1>"
            f"<p>{html.escape(text)}</p></body>").encode()
    headers = Headers({"Content-Type": "text/html; charset=utf-8", "Content-Length": str(len(body)),
                       "Cache-Control": "no-store"})
    return Response(status.value, status.phrase, headers, body)


class Bucket:
    """A token bucket: `take(n)` returns how long to wait (0: at once) to stay within `rate`."""

    def __init__(self, rate: float, burst: float, clock: Callable[[], float] = time.monotonic):
        self.rate, self.burst, self._clock = rate, burst, clock
        self.level = burst
        self.stamp = clock()

    def take(self, amount: float) -> float:
        now = self._clock()
        self.level = min(self.burst, self.level + (now - self.stamp) * self.rate)
        self.stamp = now
        self.level -= amount  # may go below zero: the debt is waited off
        return 0.0 if self.level >= 0 else -self.level / self.rate


class Admission:
    """One admitted websocket connection: its role, when it last sent something, its rate buckets."""

    def __init__(self, role: str, limits: Limits):
        self.role = role
        self.last_active = time.monotonic()
        self.events = Bucket(limits.events_per_second, limits.event_burst)
        self.bytes = Bucket(limits.bytes_per_second, limits.byte_burst)
        self.messages = 0
        self.throttled = 0.0  # seconds this connection was slowed for going over its rates


class Gate:
    """The process_request hook and the per-connection bookkeeping for one server."""

    def __init__(self, access: Access, limits: Limits, port_hint: int = 0):
        self.access = access
        self.limits = limits
        self.port = port_hint  # set to the bound port once known (the cookie's name has it)
        self.admitted: dict[Any, Admission] = {}  # ServerConnection -> Admission
        self.refused = 0
        self._lock = threading.Lock()

    @property
    def cookie_name(self) -> str:
        return f"dapf_{self.port}"  # with the port: cookies do not tell a host's ports apart

    def check(self, connection: Any, request: Request) -> Response | None:
        """None lets viser handle the request; a Response refuses it (403 or 503)."""
        role = self.access.role(request, self.cookie_name)
        websocket = request.headers.get("Upgrade", "").lower() == "websocket"
        if role is None:
            self.refused += 1
            return _page(http.HTTPStatus.FORBIDDEN, "A key is needed",
                         "This dapf server asks for its key: open the full link printed where it was started "
                         "(http://HOST:PORT/?token=...) or the follow link shown by the presenter.")
        with self._lock:
            full = len(self.admitted) >= self.limits.max_sessions
        if full:
            self.refused += 1
            return _page(http.HTTPStatus.SERVICE_UNAVAILABLE, "This dapf server is full",
                         f"All {self.limits.max_sessions} sessions are in use. Try again when someone closes "
                         f"a tab (idle tabs are closed after {self.limits.idle_seconds / 60:g} minutes).")
        if websocket:
            self._admit(connection, role)
        return None

    def response_headers(self, request: Request) -> dict[str, str]:
        """Headers to add to viser's page: the cookie that carries the key into the websocket."""
        key = self.access.key_in_query(request)
        if key is None:
            return {}
        return {"Set-Cookie": f"{self.cookie_name}={key}; Path=/; HttpOnly; SameSite=Strict",
                "Cache-Control": "no-store", "Referrer-Policy": "no-referrer"}

    def _admit(self, connection: Any, role: str) -> None:
        admission = Admission(role, self.limits)
        with self._lock:
            self.admitted[connection] = admission
        original = connection.recv

        async def recv(*args: Any, **kwargs: Any) -> Any:
            message = await original(*args, **kwargs)
            admission.last_active = time.monotonic()
            admission.messages += 1
            wait = max(admission.events.take(1), admission.bytes.take(len(message)))
            if wait > 0:
                admission.throttled += wait
                await asyncio.sleep(wait)  # over its rates: this connection is slowed, the others are not
            return message

        connection.recv = recv  # viser's consumer reads with connection.recv()
        asyncio.get_running_loop().create_task(self._forget(connection))

    async def _forget(self, connection: Any) -> None:
        await connection.wait_closed()
        self.forget(connection)

    def forget(self, connection: Any) -> None:
        with self._lock:
            self.admitted.pop(connection, None)

    def admission(self, connection: Any) -> Admission | None:
        with self._lock:
            return self.admitted.get(connection)

    def idle(self, now: float | None = None) -> list[Any]:
        """The connections that sent nothing for longer than the idle limit."""
        now = time.monotonic() if now is None else now
        with self._lock:
            return [c for c, a in self.admitted.items() if now - a.last_active > self.limits.idle_seconds]
