"""Headless Chromium for the app: launch flags, a page on a served App, and its clean shutdown.

Shared by `dapf shot`, the browser tests and the live benchmarks, so all drive the real web
client the same way (Debian's chromium through Python Playwright; see DESIGN.md).
"""

from __future__ import annotations

import os
import shutil
import socket
import time

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]
HIDE_TOASTS = ".mantine-Notifications-root, .mantine-Notification-root { display: none !important; }"


class BrowserMissing(RuntimeError):
    """No usable headless browser on this machine (the message says how to install one)."""


def browser_problem() -> str | None:
    """Why no browser can be launched here, or None when one can."""
    if not (os.path.exists(CHROMIUM) and shutil.which(CHROMIUM)):
        return f"{CHROMIUM} not found: install it with `apt-get install -y chromium` (Debian)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Python Playwright is not installed: pip install playwright (never `playwright install`)"
    return None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Browser:
    """One headless Chromium, reused for several pages; a context manager that always closes it."""

    def __init__(self) -> None:
        problem = browser_problem()
        if problem:
            raise BrowserMissing(problem)
        from playwright.sync_api import sync_playwright

        self._pw = sync_playwright().start()
        try:
            self.browser = self._pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        except Exception as exc:
            self._pw.stop()
            raise BrowserMissing(f"{CHROMIUM} did not start: {str(exc).splitlines()[0]}") from None

    def open(self, app, width: int = 1000, height: int = 700, timeout: float = 60.0):
        """A new page (own context) on `app`; returns (page, session) once the tab has planned."""
        context = self.browser.new_context(viewport={"width": width, "height": height})
        page = context.new_page()
        known = set(app.sessions)
        page.goto(f"http://127.0.0.1:{app.server.get_port()}/?fixedDpr=1")
        page.add_style_tag(content=HIDE_TOASTS)
        deadline = time.time() + timeout
        while time.time() < deadline:
            new = [s for k, s in list(app.sessions.items()) if k not in known]
            if new:
                session = new[0]
                if session.replanner.idle(max(0.1, deadline - time.time())) and session.last_plans is not None:
                    return page, session
            time.sleep(0.05)
        context.close()
        raise TimeoutError("the browser tab never connected and planned")

    def close(self) -> None:
        try:
            self.browser.close()
        finally:
            self._pw.stop()

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
