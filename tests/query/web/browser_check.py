#!/usr/bin/python3
"""Drives headless Chromium through textile-web's page over the DevTools protocol, as a user
would: the grid, a sample's page with its matches, a light dragged across the pad (the preview
must change), a photo uploaded. Writes screenshots and the sample page's DOM into --out and
prints one JSON object of what it saw; the C++ test (textile_web_test.cc) judges it.

  browser_check.py --url http://HOST:PORT --sample ID --photo FILE --out DIR [--chromium PATH]
"""
import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

import websocket  # Debian python3-websocket


class Page:
    """One page target of a running Chromium, spoken to over its WebSocket."""

    def __init__(self, ws_url):
        self.ws = websocket.create_connection(ws_url, timeout=60, suppress_origin=True)
        self.next_id = 0
        self.console = []

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self.ws.recv())
            if message.get("method") == "Runtime.exceptionThrown":
                self.console.append(message["params"]["exceptionDetails"].get("text", "exception"))
            if message.get("method") == "Runtime.consoleAPICalled" and message["params"]["type"] == "error":
                self.console.append(" ".join(str(a.get("value", "")) for a in message["params"]["args"]))
            if message.get("id") == self.next_id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message["result"]

    def eval(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def wait_for(self, expression, timeout_s, what):
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            if self.eval(expression):
                return
            if self.eval("document.getElementById('status')?.classList.contains('error') || false"):
                break  # the page reports a failure: no use waiting
            time.sleep(0.2)
        status = self.eval("document.getElementById('status')?.textContent")
        raise RuntimeError(f"no {what} within {timeout_s} s (status line: {status!r})")

    def goto(self, url):
        self.call("Page.navigate", url=url)
        self.wait_for("document.readyState === 'complete'", 30, "the page to load")

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)["data"]
        with open(path, "wb") as out:
            out.write(base64.b64decode(data))

    def mouse(self, kind, x, y):
        self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left",
                  buttons=0 if kind == "mouseReleased" else 1, clickCount=1)


def launch(chromium, profile):
    """Chromium headless on a free DevTools port; returns (process, the page's WebSocket URL)."""
    process = subprocess.Popen(
        [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--disable-extensions", "--remote-debugging-port=0", "--remote-allow-origins=*",
         f"--user-data-dir={profile}", "--window-size=1280,1100", "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    port_file = os.path.join(profile, "DevToolsActivePort")
    deadline = time.time() + 60
    while not (os.path.exists(port_file) and open(port_file).read().count("\n") >= 1):
        if process.poll() is not None or time.time() > deadline:
            raise RuntimeError("chromium did not open its DevTools port")
        time.sleep(0.1)
    port = open(port_file).read().split("\n")[0]
    for _ in range(100):
        targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list"))
        pages = [t for t in targets if t["type"] == "page"]
        if pages:
            return process, pages[0]["webSocketDebuggerUrl"]
        time.sleep(0.1)
    raise RuntimeError("chromium has no page target")


PREVIEW_DIGEST = """(async () => {
  const img = document.querySelector('#preview-frame img');
  const bytes = await (await fetch(img.src)).arrayBuffer();
  const digest = await crypto.subtle.digest('SHA-256', bytes);
  return Array.from(new Uint8Array(digest)).map((b) => b.toString(16).padStart(2, '0')).join('');
})()"""


def drag_light(page):
    """Presses on the pad's lower left, drags to its upper right, releases."""
    box = page.eval("""(() => { const r = document.getElementById('light-pad').getBoundingClientRect();
                      return [r.left, r.top, r.width]; })()""")
    left, top, width = box
    cx, cy, r = left + width / 2, top + width / 2, width / 2
    page.mouse("mousePressed", cx - 0.5 * r, cy + 0.4 * r)
    for step in range(1, 11):
        t = step / 10
        page.mouse("mouseMoved", cx + (-0.5 + 0.85 * t) * r, cy + (0.4 - 0.75 * t) * r)
    page.mouse("mouseReleased", cx + 0.35 * r, cy - 0.35 * r)


def run(args, page, report):
    page.call("Page.enable")
    page.call("Runtime.enable")
    page.goto(args.url + "/")
    page.wait_for("""document.querySelectorAll('#grid .card').length > 0 &&
                     [...document.querySelectorAll('#grid img')].every((i) => i.complete && i.naturalWidth > 0)""",
                  120, "the grid's thumbnails")
    report["grid_cards"] = page.eval("document.querySelectorAll('#grid .card').length")
    report["grid_range"] = page.eval("document.getElementById('range').textContent")
    page.screenshot(os.path.join(args.out, "grid.png"))

    page.goto(f"{args.url}/?sample={args.sample}")
    ready = "document.getElementById('{}').dataset.state === 'ready'"
    page.wait_for(f"""document.querySelectorAll('[data-match-id]').length > 0 &&
                      {ready.format('preview-frame')} && {ready.format('pair-frame')} &&
                      [...document.querySelectorAll('.match img')].every((i) => i.complete)""",
                  180, "the sample's matches and previews")
    report["sample_title"] = page.eval("document.getElementById('sample-id').textContent")
    report["match_ids"] = page.eval("[...document.querySelectorAll('[data-match-id]')].map((e) => e.dataset.matchId)")
    report["pair_title"] = page.eval("document.getElementById('pair-title').textContent")
    with open(os.path.join(args.out, "sample_dom.html"), "w") as out:
        out.write(page.eval("document.documentElement.outerHTML"))
    page.screenshot(os.path.join(args.out, "sample.png"))

    report["preview_before"] = page.eval(PREVIEW_DIGEST)
    renders = int(page.eval("document.getElementById('preview-frame').dataset.renders"))
    report["light_before"] = page.eval("document.getElementById('light-text').textContent")
    drag_light(page)
    page.wait_for(f"Number(document.getElementById('preview-frame').dataset.renders) > {renders} && "
                  f"{ready.format('preview-frame')} && {ready.format('pair-frame')}", 180, "the preview after the drag")
    report["light_after"] = page.eval("document.getElementById('light-text').textContent")
    report["preview_after"] = page.eval(PREVIEW_DIGEST)
    page.screenshot(os.path.join(args.out, "after_drag.png"))

    root = page.call("DOM.getDocument")["root"]["nodeId"]
    node = page.call("DOM.querySelector", nodeId=root, selector="#upload")["nodeId"]
    page.call("DOM.setFileInputFiles", files=[os.path.abspath(args.photo)], nodeId=node)
    page.wait_for("document.querySelectorAll('#upload-matches [data-match-id]').length > 0", 180,
                  "the matches of the uploaded photo")
    report["upload_match_ids"] = page.eval(
        "[...document.querySelectorAll('#upload-matches [data-match-id]')].map((e) => e.dataset.matchId)")
    report["upload_status"] = page.eval("document.getElementById('status').textContent")
    page.wait_for("[...document.querySelectorAll('#upload-matches img')].every((i) => i.complete)", 60,
                  "the upload matches' thumbnails")
    page.screenshot(os.path.join(args.out, "upload.png"))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--url", required=True)
    parser.add_argument("--sample", required=True)
    parser.add_argument("--photo", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    report = {}
    profile = tempfile.mkdtemp(prefix="textile_chromium_")
    process = None
    try:
        process, ws_url = launch(args.chromium, profile)
        page = Page(ws_url)
        try:
            run(args, page, report)
        finally:
            report["console_errors"] = page.console
    except Exception as error:  # reported, the test fails on it
        report["error"] = str(error)
    finally:
        if process:
            process.kill()
            process.wait()
        shutil.rmtree(profile, ignore_errors=True)
    print(json.dumps(report))
    return 1 if "error" in report else 0


if __name__ == "__main__":
    sys.exit(main())
