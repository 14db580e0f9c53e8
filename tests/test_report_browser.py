"""report.html in a real browser: headless Chromium with the network off.

Chromium is driven over the DevTools protocol: the page is opened from disk,
every script exception, console error, log error and network request that is
not to the page itself or a ``data:`` URI is collected, and the plotly views
are checked to have drawn their SVG and WebGL layers.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

from wrenchset.report.workspace_report import write_workspace_report
from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "robocrane_6x6.yaml"

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
if CHROMIUM is None and not os.environ.get("CI"):
    pytest.skip("chromium is not installed (apt-get install chromium); CI, where it is required, "
                "sets CI and fails instead", allow_module_level=True)

# Network off: no proxy is reachable and no host name resolves.
OFFLINE_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-proxy-server", "--proxy-server=127.0.0.1:9",
    "--host-resolver-rules=MAP * ~NOTFOUND",
    # WebGL on the CPU (SwiftShader), since there is no GPU in headless CI.
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
]

RENDER_CHECK = """
(() => {
  const views = Array.from(document.querySelectorAll('.js-plotly-plot'));
  return JSON.stringify({
    views: views.length,
    svg: views.filter(v => v.querySelector('svg.main-svg')).length,
    gl: views.filter(v => v.querySelector('.gl-container canvas, canvas')).length,
    scenes: views.filter(v => v._fullLayout && v._fullLayout.scene && v._fullLayout.scene._scene).length,
    nogl: document.body.innerText.includes('WebGL is not supported'),
    images: Array.from(document.images).filter(i => i.complete && i.naturalWidth > 0).length,
    allImages: document.images.length,
    title: document.title,
    plotly: typeof Plotly !== 'undefined',
    figures: document.querySelectorAll('script.wrenchset-figure').length,
    notes: Array.from(document.querySelectorAll('.view-note')).map(n => n.textContent),
  });
})()
"""


@pytest.fixture(scope="module")
def report_html(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("browser-report")
    plan = plan_sweep(CONFIG, SweepSettings(resolution=7, orientations="0,0,0", elastic_samples=10))
    result = run_sweep(plan, out, workers=1)
    return write_workspace_report(result, out, dpi=40).html


class DevTools:
    """The smallest DevTools-protocol client: send commands, keep every event."""

    def __init__(self, url: str):
        import websocket

        self.ws = websocket.create_connection(url, timeout=30, suppress_origin=True)
        self.next_id = 0
        self.events: list[dict] = []

    def call(self, method: str, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_for(self, method: str, timeout: float = 30.0) -> dict:
        deadline = time.monotonic() + timeout
        for ev in self.events:
            if ev.get("method") == method:
                return ev
        while time.monotonic() < deadline:
            self.ws.settimeout(max(0.1, deadline - time.monotonic()))
            msg = json.loads(self.ws.recv())
            self.events.append(msg)
            if msg.get("method") == method:
                return msg
        raise TimeoutError(method)


def _devtools_url(profile: Path, proc: subprocess.Popen) -> str:
    marker = profile / "DevToolsActivePort"
    deadline = time.monotonic() + 30
    while not marker.exists():
        if proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"chromium did not start: {proc.stderr.read().decode(errors='replace')[-2000:]}")
        time.sleep(0.1)
    port = marker.read_text().split()[0]
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))
    targets = json.loads(opener.open(f"http://127.0.0.1:{port}/json/list", timeout=10).read())
    return next(t["webSocketDebuggerUrl"] for t in targets if t["type"] == "page")


def inspect_page(html: Path, profile: Path) -> dict:
    """Open ``html`` in headless Chromium; what it rendered, raised, logged and fetched."""
    assert CHROMIUM is not None, "chromium is required in CI: apt-get install chromium"
    proc = subprocess.Popen([CHROMIUM, *OFFLINE_FLAGS, f"--user-data-dir={profile}", "--remote-debugging-port=0",
                             "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        dt = DevTools(_devtools_url(profile, proc))
        for domain in ("Runtime", "Log", "Page", "Network"):
            dt.call(f"{domain}.enable")
        page_url = html.as_uri()
        dt.call("Page.navigate", url=page_url)
        dt.wait_for("Page.loadEventFired")
        state = {}
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:  # plotly is unpacked, then draws, after load
            state = json.loads(dt.call("Runtime.evaluate", expression=RENDER_CHECK, returnByValue=True)
                               ["result"]["value"])
            drawn = state["views"] and state["scenes"] == state["views"] and state["gl"] == state["views"]
            if drawn or not state["figures"]:
                break
            time.sleep(0.2)
        time.sleep(0.5)
        dt.call("Runtime.evaluate", expression="1")  # drain the events sent meanwhile
    finally:
        proc.kill()
        proc.wait()
    ev = dt.events
    return {
        "state": state,
        "exceptions": [e["params"]["exceptionDetails"] for e in ev if e.get("method") == "Runtime.exceptionThrown"],
        "console": [e["params"] for e in ev if e.get("method") == "Runtime.consoleAPICalled"
                    and e["params"]["type"] in ("error", "assert")],
        "log_errors": [e["params"]["entry"] for e in ev if e.get("method") == "Log.entryAdded"
                       and e["params"]["entry"]["level"] == "error"],
        "fetched": [e["params"]["request"]["url"] for e in ev if e.get("method") == "Network.requestWillBeSent"
                    and not e["params"]["request"]["url"].startswith(("data:", page_url))],
    }


def test_report_renders_offline_without_script_errors(report_html: Path, tmp_path: Path):
    seen = inspect_page(report_html, tmp_path / "profile")
    state = seen["state"]
    assert seen["exceptions"] == []
    assert seen["console"] == []
    assert seen["log_errors"] == []
    assert seen["fetched"] == [], "the report must not fetch anything"
    assert state["title"].startswith("wrenchset workspace report")
    assert state["views"] >= 1
    assert state["svg"] == state["views"], state
    assert state["scenes"] == state["views"] and state["gl"] == state["views"], state
    assert state["views"] == state["figures"] and state["notes"] == [], state  # every view drawn, no note left
    assert not state["nogl"]
    assert state["allImages"] >= 3 and state["images"] == state["allImages"], state


def test_the_check_sees_script_errors_and_fetches(tmp_path: Path):
    page = tmp_path / "broken.html"
    page.write_text("<html><head><title>x</title><script src='https://cdn.example.org/x.js'></script></head>"
                    "<body><script>undefinedFunction();</script></body></html>")
    seen = inspect_page(page, tmp_path / "profile")
    assert len(seen["exceptions"]) == 1 and "undefinedFunction" in json.dumps(seen["exceptions"])
    assert any("cdn.example.org" in url for url in seen["fetched"])
    assert seen["state"]["views"] == 0
