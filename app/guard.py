"""The server's guard: the access gate installed in viser, idle tabs closed, planning held until ready.

`Guard.start` builds the ViserServer behind the gate (vhook.py), starts the warm-up (the compiled
inner loops, so the first tab does not wait for numba) and the idle reaper. Sessions plan through
`Guard.planner`, which waits for the warm-up; a tab joining before it ends says "preparing".
"""

from __future__ import annotations

import html
import logging
import threading
from dataclasses import replace
from collections.abc import Callable
from typing import Any

import viser

from dapf_core import Plans, plan

from .access import FOLLOW, Access, Gate, Limits
from .vhook import client_ids, close_connection, connection_of, gated_viser

log = logging.getLogger("dapf.app")
PREPARING = "**preparing**: the planners' inner loops are being compiled (once after install); planning starts when they are ready"


class Guard:
    """The gate of one server, its warm-up and its idle reaper."""

    def __init__(self, access: Access, limits: Limits, prepare: Callable[[], None] | None = None):
        self.access, self.limits = access, limits
        self.gate = Gate(access, limits)
        self.ready = threading.Event()
        self.server: viser.ViserServer | None = None
        self.idle_closed = 0  # tabs closed for being idle (tests read it)
        self._prepare = prepare
        self._stopped = threading.Event()
        self._threads: list[threading.Thread] = []

    def start(self, host: str, port: int) -> viser.ViserServer:
        self.server = gated_viser(self.gate, host=host, port=port, verbose=False)
        if self._prepare is None:
            self.ready.set()
        else:
            self._threads.append(threading.Thread(target=self._warm_up, daemon=True, name="dapf-warm-up"))
        self._threads.append(threading.Thread(target=self._reap, daemon=True, name="dapf-idle-reaper"))
        for thread in self._threads:
            thread.start()
        return self.server

    def stop(self) -> None:
        self._stopped.set()
        self.ready.set()  # nothing waits for a warm-up of a stopped server

    def allow_followers(self, follow_key: str) -> None:
        """From now on `follow_key` admits followers (the panel's *Present to the class* on a server
        started without `--present`)."""
        self.access = replace(self.access, follow_key=follow_key)
        self.gate.access = self.access

    # ---- readiness -------------------------------------------------------------------------
    def _warm_up(self) -> None:
        try:
            assert self._prepare is not None
            self._prepare()
        except Exception:  # planning still works, it compiles on first use instead
            log.exception("preparing the compiled inner loops failed; they compile on first use")
        finally:
            self.ready.set()

    def planner(self, *args: Any, **kwargs: Any) -> Plans:
        """dapf_core's plan, once the warm-up has finished."""
        self.ready.wait()
        return plan(*args, **kwargs)

    def joined(self, client_id: int, session: Any, tab: Any) -> None:
        """A tab has its session: say "preparing" while the warm-up runs."""
        if not self.ready.is_set():
            tab.panel.show_status(PREPARING)

    # ---- who is connected ------------------------------------------------------------------
    def role(self, client_id: int) -> str:
        """FULL or FOLLOW: what the key this client connected with allows (FOLLOW, the lesser, when
        its admission is already gone: a connection closing as it joins)."""
        assert self.server is not None
        admission = self.gate.admission(connection_of(self.server, client_id))
        return admission.role if admission is not None else FOLLOW

    def _reap(self) -> None:
        period = min(5.0, max(0.05, self.limits.idle_seconds / 4))
        while not self._stopped.wait(period):
            assert self.server is not None
            idle = self.gate.idle()
            if not idle:
                continue
            ids = client_ids(self.server)
            minutes = f"{self.limits.idle_seconds / 60:g}"
            for connection in idle:
                client_id = ids.get(connection)
                if client_id is None:
                    continue
                self.idle_closed += 1
                self.gate.forget(connection)
                close_connection(self.server, client_id,
                                 html.escape(f"closed after {minutes} idle minutes; the page starts afresh"))
