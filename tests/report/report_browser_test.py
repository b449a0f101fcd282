#!/usr/bin/python3
"""`flocsim report` opened in a real browser: headless Chromium loads the page from disk, driven
over the DevTools protocol (--remote-debugging-pipe: JSON messages ending in NUL on fds 3 and 4).

Checks: the picture in the player is the first frame (pixel for pixel against its PNG), each
plot shows its curve, moving the slider to the end shows the last frame, Play advances the
frames, and every request the page makes is a file:// URL inside the report folder (no network).

Usage: report_browser_test.py FLOCSIM TRAJECTORY.h5 WORK_DIR. Exit 77 (skipped) without Chromium.
"""
import base64
import io
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np
from PIL import Image

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--remote-debugging-pipe"]


class DevTools:
    def __init__(self, chromium, user_data_dir):
        to_child_r, self.to_child = os.pipe()
        self.from_child, from_child_w = os.pipe()

        def wire():  # the child reads commands on fd 3 and answers on fd 4
            r, w = os.dup(to_child_r), os.dup(from_child_w)  # neither is then 3 or 4
            os.dup2(r, 3)
            os.dup2(w, 4)

        self.proc = subprocess.Popen(
            [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={user_data_dir}", "about:blank"],
            pass_fds=(3, 4, to_child_r, from_child_w), preexec_fn=wire,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_child_r)
        os.close(from_child_w)
        self.next_id = 0
        self.buffer = b""
        self.events = []

    def _read_message(self):
        while b"\0" not in self.buffer:
            chunk = os.read(self.from_child, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the DevTools pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method, params=None, session=None):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.to_child, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._read_message()
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]
            self.events.append(reply)

    def wait_event(self, method, timeout=30):
        deadline = time.time() + timeout
        while time.time() < deadline:
            for i, e in enumerate(self.events):
                if e.get("method") == method:
                    return self.events.pop(i)
            self.events.append(self._read_message())
        raise RuntimeError(f"no {method} within {timeout} s")

    def close(self):
        try:
            self.send("Browser.close")
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def fail(message):
    print("FAIL:", message)
    sys.exit(1)


def main():
    flocsim, trajectory, work = sys.argv[1:4]
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        print("SKIP: Chromium is not installed (Debian: apt-get install chromium; "
              "scripts/install-deps.sh installs it)")
        return 77
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    report = os.path.join(work, "report")
    subprocess.run([flocsim, "report", trajectory, "-o", report], check=True,
                   stdout=subprocess.DEVNULL)
    frames = sorted(f for f in os.listdir(os.path.join(report, "run1")) if f.endswith(".png"))
    if len(frames) < 2:
        fail(f"expected several frames in {report}/run1, found {frames}")

    tools = DevTools(chromium, os.path.join(work, "profile"))
    try:
        target = tools.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = tools.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        s = lambda method, params=None: tools.send(method, params, session)
        s("Page.enable")
        s("Network.enable")
        s("Emulation.setDeviceMetricsOverride",
          {"width": 1100, "height": 2600, "deviceScaleFactor": 1, "mobile": False})
        url = "file://" + os.path.abspath(os.path.join(report, "index.html"))
        s("Page.navigate", {"url": url})
        tools.wait_event("Page.loadEventFired")

        def evaluate(expression):
            result = s("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                            "awaitPromise": True})
            if "exceptionDetails" in result:
                fail(f"{expression}: {result['exceptionDetails']}")
            return result["result"]["value"]

        def shot(rect=None):
            params = {"format": "png"}
            if rect:
                params["clip"] = {**rect, "scale": 1}
            data = base64.b64decode(s("Page.captureScreenshot", params)["data"])
            return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"), dtype=np.int16)

        page = shot()
        Image.fromarray(page.astype(np.uint8)).save(os.path.join(work, "page.png"))
        # The picture inside the image's border, on whole pixels as the browser snaps it.
        img_rect = evaluate("""(() => { const img = document.querySelector('.player img');
            const r = img.getBoundingClientRect(); return {x: Math.round(r.x + img.clientLeft),
            y: Math.round(r.y + img.clientTop), width: img.clientWidth,
            height: img.clientHeight}; })()""")

        def frame_png(name):
            return np.asarray(Image.open(os.path.join(report, "run1", name)).convert("RGB"),
                              dtype=np.int16)

        def differs(a, b):  # mean absolute difference per channel [0, 255]
            if a.shape != b.shape:
                return 255.0
            return float(np.abs(a - b).mean())

        first = shot(img_rect)
        # Drawn 1:1, the player shows the PNG's pixels; 2/255 allows the browser's colour
        # handling, while a different frame differs by far more (checked below).
        if differs(first, frame_png(frames[0])) > 2.0:
            fail(f"the player does not show {frames[0]} ({first.shape} vs {frame_png(frames[0]).shape}, {img_rect}; mean difference "
                 f"{differs(first, frame_png(frames[0])):.2f})")

        plots = evaluate("""Array.from(document.querySelectorAll('svg.plot')).map(e => {
            const r = e.getBoundingClientRect(); return {x: r.x, y: r.y, width: r.width,
            height: r.height}; })""")
        if len(plots) < 4:
            fail(f"expected 4 plots, found {len(plots)}")
        series = np.array([0x1F, 0x5F, 0xA8])  # the first run's colour
        for i, rect in enumerate(plots):
            if rect["y"] + rect["height"] > 2600:
                fail(f"plot {i} lies below the screenshot")
            pixels = shot(rect)
            drawn = int((np.abs(pixels - series).max(axis=2) < 40).sum())
            if drawn < 50:
                fail(f"plot {i} shows no curve ({drawn} pixels of the series colour)")

        last = len(frames) - 1
        evaluate(f"""new Promise(done => {{ const img = document.querySelector('.player img');
            img.addEventListener('load', () => done(true), {{once: true}});
            const slider = document.querySelector('.player .slider'); slider.value = {last};
            slider.dispatchEvent(new Event('input')); }})""")
        moved = shot(img_rect)
        if differs(moved, frame_png(frames[-1])) > 2.0:
            fail(f"after moving the slider the player does not show {frames[-1]}")
        if differs(moved, first) < 1.0:
            fail("moving the slider did not change the picture")
        label = evaluate("document.querySelector('.player .label').textContent")
        if f"frame {last + 1} of {len(frames)}" not in label:
            fail(f"label after the slider moved: {label!r}")

        playing = evaluate("""new Promise(done => { const slider = document.querySelector(
            '.player .slider'); const button = document.querySelector('.player .play');
            button.click(); setTimeout(() => { const v = Number(slider.value); button.click();
            done([v, button.textContent]); }, 700); })""")
        if playing[0] == last or playing[1] != "Play":
            fail(f"Play did not advance the frames and stop again: {playing}")

        requests = [e["params"]["request"]["url"] for e in tools.events
                    if e.get("method") == "Network.requestWillBeSent"]
        base = "file://" + os.path.abspath(report) + "/"
        outside = [u for u in requests if not u.startswith(base)]
        if outside:
            fail(f"the page asked for something outside its folder: {outside}")
        print(f"ok: first frame shown (mean difference {differs(first, frame_png(frames[0])):.3f}/255), "
              f"last after the slider ({differs(moved, frame_png(frames[-1])):.3f}/255; "
              f"{differs(moved, first):.2f}/255 from the first); {len(plots)} plots drawn; "
              f"{len(requests)} requests, all under {base}; screenshot {os.path.join(work, 'page.png')}")
    finally:
        tools.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
