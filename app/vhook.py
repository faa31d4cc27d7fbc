"""The one place that reaches into viser's internals: a gate in front of its HTTP and websocket
handler, and a script run on one client's page (`run_javascript`, for viewport.py).

viser 1.1 (viser/infra/_infra.py, `WebsockServer._background_worker`) serves its page and its
websocket from one `websockets.asyncio.server.serve(ws_handler, ..., process_request=...)` call,
made on its own thread while `ViserServer.__init__` waits for the port to be bound. `gated_viser`
swaps that `serve` for the length of the constructor only, and composes the gate's check in
front of viser's own process_request. Anything else calling `serve` meanwhile passes through
untouched. If viser's internals are not the ones this was written against, it raises rather
than serve an ungated app.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import viser
import websockets.asyncio.server

from .access import Gate

TESTED = "1.1."  # viser's minor version this hook was written against (pyproject pins >=1.1,<1.2)
_VISER_HANDLER = "WebsockServer._background_worker.<locals>.ws_handler"
_constructing = threading.Lock()  # the swap is process-wide: one gated constructor at a time


class ViserChanged(RuntimeError):
    """viser's server setup is not the one the gate hooks into."""


def _check_version() -> None:
    if not viser.__version__.startswith(TESTED):
        raise ViserChanged(f"dapf's access gate was written for viser {TESTED}x, found {viser.__version__}: "
                           "refusing to serve without it (see app/vhook.py)")
    from viser.infra import _infra

    if getattr(_infra, "websockets", None) is not websockets:
        raise ViserChanged("viser.infra no longer serves through websockets.asyncio.server: the access gate "
                           "cannot be installed (see app/vhook.py)")


def gated_viser(gate: Gate, **kwargs: Any) -> viser.ViserServer:
    """A ViserServer(**kwargs) whose every request passes `gate.check` first; raises ViserChanged
    when viser's serve call was not seen (its internals changed)."""
    _check_version()
    module = websockets.asyncio.server
    seen: list[bool] = []
    with _constructing:
        original = module.serve

        def serve(handler: Callable[..., Any], *args: Any, process_request: Any = None, **options: Any) -> Any:
            if getattr(handler, "__qualname__", "") != _VISER_HANDLER:
                return original(handler, *args, process_request=process_request, **options)
            seen.append(True)
            inner = process_request

            def gated(connection: Any, request: Any) -> Any:
                refused = gate.check(connection, request)
                if refused is not None:
                    return refused
                response = inner(connection, request) if inner is not None else None
                if response is not None:
                    for name, value in gate.response_headers(request).items():
                        response.headers[name] = value
                return response

            return original(handler, *args, process_request=gated, **options)

        setattr(module, "serve", serve)  # noqa: B010 (a class attribute mypy will not let be reassigned)
        try:
            server = viser.ViserServer(**kwargs)
        finally:
            setattr(module, "serve", original)  # noqa: B010
    inner = getattr(server, "_websock_server", None)
    if not seen or not all(hasattr(inner, a) for a in ("_live_connections", "_background_event_loop")):
        server.stop()
        raise ViserChanged("viser did not start its server through websockets.asyncio.server.serve with its "
                           "ws_handler: the access gate is not installed (see app/vhook.py)")
    gate.port = server.get_port()
    return server


def connection_of(server: viser.ViserServer, client_id: int) -> Any:
    """The websocket connection (websockets ServerConnection) of a connected client, or None."""
    return server._websock_server._live_connections.get(client_id)  # type: ignore[attr-defined]


def close_connection(server: viser.ViserServer, client_id: int, reason: str) -> None:
    """Close one client's websocket from any thread (code 1002: viser's page shows `reason`)."""
    import asyncio

    connection = connection_of(server, client_id)
    loop = server._websock_server._background_event_loop  # type: ignore[attr-defined]
    if connection is not None and loop is not None:
        asyncio.run_coroutine_threadsafe(connection.close(1002, reason[:120]), loop)


def client_ids(server: viser.ViserServer) -> dict[Any, int]:
    """Each live websocket connection's client id."""
    live = dict(server._websock_server._live_connections)  # type: ignore[attr-defined]
    return {connection: client_id for client_id, connection in live.items()}


def run_javascript(client: viser.ClientHandle, source: str) -> None:
    """Run `source` (a function body) once on one client's page, in order with the messages sent
    before it (viser's RunJavascriptMessage, which it uses itself to load plotly.js)."""
    from viser import _messages

    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=source))  # type: ignore[attr-defined]
