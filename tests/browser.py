"""Headless Chromium driven over the DevTools protocol on a pipe (``--remote-debugging-pipe``):
no websocket client, no extra package.  Chromium reads JSON commands, each ending in a NUL
byte, on its file descriptor 3 and writes replies and events the same way on 4.

``inspect_page(path)`` opens a local file, waits for its load event and returns what a test
needs: console errors and uncaught exceptions, failed loads (the Log domain), every <img>
with its load state and natural size, and a PNG screenshot.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-pipe")


def chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        exe = shutil.which(name)
        if exe:
            return exe
    return None


@dataclass
class PageReport:
    errors: list[str] = field(default_factory=list)  # console errors, exceptions, failed loads
    images: list[dict] = field(default_factory=list)  # {complete, width, height, alt}
    screenshot: bytes = b""
    title: str = ""


class _Pipe:
    def __init__(self, exe: str, profile: str, width: int, height: int):
        r_cmd, self._w_cmd = os.pipe()  # we write commands, Chromium reads them on fd 3
        self._r_ev, w_ev = os.pipe()  # Chromium writes on fd 4

        def child_fds():  # fresh inheritable copies, then exactly fds 3 and 4
            a, b = os.dup(r_cmd), os.dup(w_ev)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen([exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}",
                                      "about:blank"], preexec_fn=child_fds, close_fds=False,
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(r_cmd)
        os.close(w_ev)
        self._buf, self._id, self.events = b"", 0, []

    def _recv(self, deadline: float) -> dict:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("Chromium did not answer in time")
            ready, _, _ = select.select([self._r_ev], [], [], left)
            if ready:
                chunk = os.read(self._r_ev, 1 << 20)
                if not chunk:
                    raise EOFError("Chromium closed the DevTools pipe")
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, params: dict | None = None, session: str | None = None, timeout: float = 30.0):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w_cmd, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            m = self._recv(deadline)
            if m.get("id") == self._id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_for(self, method: str, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while not any(e.get("method") == method for e in self.events):
            self.events.append(self._recv(deadline))

    def close(self) -> None:
        try:
            self.call("Browser.close", timeout=10)
        except (TimeoutError, EOFError, RuntimeError, OSError):
            pass
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._w_cmd, self._r_ev):
            try:
                os.close(fd)
            except OSError:
                pass


IMAGES_JS = ("JSON.stringify({title: document.title, images: Array.from(document.images).map(i => "
             "({complete: i.complete, width: i.naturalWidth, height: i.naturalHeight, alt: i.alt}))})")


def inspect_page(path: str | Path, width: int = 1280, height: int = 2000, settle: float = 0.5) -> PageReport:
    exe = chromium()
    if exe is None:
        raise FileNotFoundError("chromium is not installed")
    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    pipe = _Pipe(exe, profile, width, height)
    try:
        target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        sid = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page.enable", "Runtime.enable", "Log.enable"):
            pipe.call(domain, session=sid)
        pipe.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}, session=sid)
        pipe.call("Page.navigate", {"url": Path(path).resolve().as_uri()}, session=sid)
        pipe.wait_for("Page.loadEventFired")
        time.sleep(settle)
        info = json.loads(pipe.call("Runtime.evaluate", {"expression": IMAGES_JS, "returnByValue": True},
                                    session=sid)["result"]["value"])
        shot = base64.b64decode(pipe.call("Page.captureScreenshot", {"format": "png"}, session=sid)["data"])
        report = PageReport(images=info["images"], screenshot=shot, title=info["title"])
        for e in pipe.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                report.errors.append("console: " + " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"]))
            elif m == "Runtime.exceptionThrown":
                d = p["exceptionDetails"]
                report.errors.append("exception: " + d.get("exception", {}).get("description", d.get("text", "")))
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                report.errors.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}")
        return report
    finally:
        pipe.close()
        shutil.rmtree(profile, ignore_errors=True)
