"""Headless Chromium for the app: launch flags, a page on a served App, and its clean shutdown.

Shared by `dapf shot`, the browser tests and the live benchmarks, so all drive the real web
client the same way (a Chromium driven by Python Playwright, with the flags that make WebGL render
in software on a machine without a GPU).
"""

from __future__ import annotations

import os
import shutil
import socket
import time

DEFAULT_CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]
HIDE_TOASTS = ".mantine-Notifications-root, .mantine-Notification-root { display: none !important; }"
INSTALL_HINT = ("install it with `apt-get install -y chromium` (Debian/Ubuntu) or point DAPF_CHROMIUM "
                "(dapf shot --browser) at a Chromium executable")


class BrowserMissing(RuntimeError):
    """No usable headless browser on this machine (the message says how to install one)."""


def chromium_path() -> str | None:
    """The browser to launch: $DAPF_CHROMIUM, else the system's Chromium, else None (Playwright's own).

    An explicit $DAPF_CHROMIUM is returned as given, even when it does not exist (browser_problem says so).
    """
    explicit = os.environ.get("DAPF_CHROMIUM")
    if explicit:
        return explicit
    for candidate in (DEFAULT_CHROMIUM, "chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(candidate)
        if found:
            return found
    return None


def _playwright_browser() -> str | None:
    """The Chromium a `playwright install` put on this machine, if any."""
    try:
        from playwright.sync_api import sync_playwright

        with sync_playwright() as pw:
            path = pw.chromium.executable_path
    except Exception:
        return None
    return path if path and os.path.exists(path) else None


def browser_problem() -> str | None:
    """Why no browser can be launched here, or None when one can."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Python Playwright is not installed: pip install 'dapf[shot]'"
    path = chromium_path()
    if path is not None:
        if os.environ.get("DAPF_CHROMIUM") and not (os.path.exists(path) and os.access(path, os.X_OK)):
            return f"DAPF_CHROMIUM={path} is not an executable file: {INSTALL_HINT}"
        return None
    if _playwright_browser() is None:
        return f"no Chromium found: {INSTALL_HINT}"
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
            tag = os.environ.get("DAPF_BROWSER_TAG")  # marks this run's browser process (tests find leftovers by it)
            args = [*FLAGS, f"--dapf-tag={tag}"] if tag else FLAGS
            self.browser = self._pw.chromium.launch(executable_path=chromium_path(), args=args)
        except Exception as exc:
            self._pw.stop()
            raise BrowserMissing(f"{chromium_path() or 'Chromium'} did not start: {str(exc).splitlines()[0]}") from None

    def open(self, app, width: int = 1000, height: int = 700, timeout: float = 60.0, device_scale_factor: float = 1.0,
             dpr: float = 1.0):
        """A new page (own context) on `app`; returns (page, session) once the tab has planned.
        `width` x `height` are CSS pixels; `device_scale_factor` is the screen's (2: a Retina laptop) and
        `dpr` the canvas's rendering ratio viser is held at (its fixedDpr; viser lowers it on slow frames)."""
        context = self.browser.new_context(viewport={"width": width, "height": height},
                                           device_scale_factor=device_scale_factor)
        page = context.new_page()
        known = set(app.sessions)
        page.goto(f"http://127.0.0.1:{app.server.get_port()}/?fixedDpr={dpr:g}")
        page.add_style_tag(content=HIDE_TOASTS)
        deadline = time.time() + timeout
        while time.time() < deadline:
            new = [s for k, s in list(app.sessions.items()) if k not in known]
            if new:
                session = new[0]
                if session.replanner.idle(max(0.1, deadline - time.time())) and session.last_plans is not None:
                    camera = app.tab_of(session).scene.camera
                    while not camera.page_measures and time.time() < deadline:  # framed in the page's layout
                        time.sleep(0.05)
                    return page, session
            time.sleep(0.05)
        context.close()
        raise TimeoutError("the browser tab never connected and planned")

    def close(self) -> None:
        try:
            self.browser.close()
        finally:
            self._pw.stop()

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
