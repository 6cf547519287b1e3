"""A page drawn by Debian's headless Chromium that answers the test itself: the page posts what
it found (JSON, or a sentence starting ERROR) to ``/report`` on the test's server of its
folder, and Chromium is ended then, or at the deadline. One process, no fixed sleep."""

from __future__ import annotations

import functools
import http.server
import json
import queue
import subprocess
import threading
from pathlib import Path
from typing import Any

import pytest


class _Reports(http.server.SimpleHTTPRequestHandler):
    """Serves the folder; a POST to /report is the page's answer."""

    answers: queue.Queue[str]

    def do_POST(self) -> None:
        length = int(self.headers.get("Content-Length", 0))
        self.answers.put(self.rfile.read(length).decode())
        self.send_response(204)
        self.end_headers()

    def log_message(self, *args) -> None:
        pass


def page_report(folder: Path, page: str, size: tuple[int, int],
                deadline: float = 240.0) -> dict[str, Any]:
    """Open ``folder/page`` in one headless Chromium; the JSON the page posts."""
    answers: queue.Queue[str] = queue.Queue()
    handler = type("Handler", (_Reports,), {"answers": answers})
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(handler, directory=str(folder)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    browser = subprocess.Popen(
        ["chromium", "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", f"--window-size={size[0]},{size[1]}",
         f"--user-data-dir={folder / '.chromium-profile'}",
         f"http://127.0.0.1:{server.server_port}/{page}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        text = answers.get(timeout=deadline)
    except queue.Empty:
        text = f"no answer from the page in {deadline:g} s"
    finally:
        browser.terminate()
        try:
            errors = browser.communicate(timeout=30)[1]
        except subprocess.TimeoutExpired:
            browser.kill()
            errors = browser.communicate()[1]
        server.shutdown()
        server.server_close()
    if not text.startswith("{"):
        pytest.fail(f"{page}: {text[:1500]} {errors[-1500:]}")
    report: dict[str, Any] = json.loads(text)
    return report
