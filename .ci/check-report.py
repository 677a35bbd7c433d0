#!/usr/bin/env python3
"""Opens an fsid HTML report in headless Chromium and checks it as a reader
would see it: every <figure> holds a drawn SVG, every interactive chart is
drawn, a scripted drag zooms the first chart (its visible time range
narrows), hovering shows the tooltip, a click in the legend hides a series,
and the console stays free of errors. Saves a full-page screenshot and
prints the time from navigation to the first painted frame after load.

Talks to Chromium over the DevTools protocol on a pipe
(--remote-debugging-pipe): Python's standard library only, nothing to
install beyond Debian's chromium.

usage: check-report.py REPORT.html SCREENSHOT.png
"""
import base64
import json
import os
import shutil
import subprocess
import sys
import time


class Browser:
    def __init__(self):
        exe = shutil.which("chromium") or shutil.which("chromium-browser")
        if not exe:
            sys.exit("error: no chromium on PATH")
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()

        def wire():
            # Through fresh descriptors: either pipe end may already be 3 or 4.
            r, w = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(r, 3)
            os.dup2(w, 4)

        self.proc = subprocess.Popen(
            [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
             "--remote-debugging-pipe", "--no-first-run", "--hide-scrollbars", "about:blank"],
            # The fds are wired after the fork; closing the others would close them.
            close_fds=False, preexec_fn=wire,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []

    def _read(self):
        while b"\0" not in self.buffer:
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method, params=None, session=None):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.to_browser, json.dumps(message).encode() + b"\0")
        while True:
            m = self._read()
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_for(self, method, timeout=60):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for i, m in enumerate(self.events):
                if m.get("method") == method:
                    return self.events.pop(i)
            self.events.append(self._read())
        raise RuntimeError(f"no {method} within {timeout} s")

    def close(self):
        self.proc.kill()
        self.proc.wait()


class Page:
    def __init__(self, browser, width=1200, height=1000):
        self.b = browser
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.s = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.send(f"{domain}.enable")
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})

    def send(self, method, params=None):
        return self.b.send(method, params, self.s)

    def eval(self, expression):
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                            "awaitPromise": True})
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression[:60]}...: {r['exceptionDetails']}")
        return r["result"].get("value")

    def mouse(self, kind, x, y, buttons=0, button="none", clicks=0):
        self.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": button,
                                               "buttons": buttons, "clickCount": clicks})

    def errors(self):
        out = []
        for m in self.b.events:
            p = m.get("params", {})
            if m.get("method") == "Runtime.exceptionThrown":
                out.append(p["exceptionDetails"].get("exception", {}).get("description", str(p)))
            elif m.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(" ".join(str(a.get("value", a.get("description"))) for a in p["args"]))
            elif m.get("method") == "Log.entryAdded" and p["entry"]["level"] == "error":
                out.append(p["entry"]["text"])
        return out


FIGURES = """(() => {
  const figures = [...document.querySelectorAll('figure')];
  const drawn = figures.filter(f => {
    const svg = f.querySelector('svg');
    return svg && svg.getBoundingClientRect().width > 100 &&
      svg.querySelectorAll('polyline,rect,path,circle,polygon').length > 10;
  });
  const charts = [...document.querySelectorAll('div.chart')];
  const live = (window.fsidCharts || []).filter(u => {
    const c = u.ctx.canvas;
    if (c.width < 100 || c.height < 50) return false;
    const px = u.ctx.getImageData(0, 0, c.width, c.height).data;
    let ink = 0;
    for (let i = 3; i < px.length; i += 4 * 7) if (px[i] > 0) ink++;
    return ink > 200;
  });
  return {figures: figures.length, drawn: drawn.length, charts: charts.length, live: live.length};
})()"""


def zoom_and_hover(page):
    """Drags across the middle of the first chart; returns what changed."""
    page.eval("window.fsidCharts[0].root.scrollIntoView({block: 'center'})")
    box = page.eval("""(() => { const u = window.fsidCharts[0], r = u.over.getBoundingClientRect();
        return {x: r.left, y: r.top, w: r.width, h: r.height,
                min: u.scales.x.min, max: u.scales.x.max}; })()""")
    y = box["y"] + box["h"] / 2
    x0, x1 = box["x"] + 0.3 * box["w"], box["x"] + 0.6 * box["w"]
    page.mouse("mouseMoved", x0, y)
    hover = page.eval("""(() => { const t = document.querySelector('.fsid-tooltip');
        return t && t.style.display === 'block' ? t.textContent : null; })()""")
    page.mouse("mousePressed", x0, y, buttons=1, button="left", clicks=1)
    for k in range(1, 11):
        page.mouse("mouseMoved", x0 + (x1 - x0) * k / 10, y, buttons=1)
    page.mouse("mouseReleased", x1, y, button="left", clicks=1)
    after = page.eval("(() => { const u = window.fsidCharts[0]; return [u.scales.x.min, u.scales.x.max]; })()")
    # A click on the first series' legend entry hides it.
    shown = page.eval("""(() => { const u = window.fsidCharts[0];
        const item = u.root.querySelectorAll('.u-legend .u-series')[1];
        (item.querySelector('th') || item).click(); return u.series[1].show; })()""")
    return box, after, hover, shown


def screenshot(page, path):
    metrics = page.send("Page.getLayoutMetrics")
    size = metrics.get("cssContentSize") or metrics["contentSize"]
    height = min(int(size["height"]), 30000)
    shot = page.send("Page.captureScreenshot", {
        "format": "png", "captureBeyondViewport": True,
        "clip": {"x": 0, "y": 0, "width": 1200, "height": height, "scale": 1}})
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "wb") as f:
        f.write(base64.b64decode(shot["data"]))
    return height


def main():
    report, shot = os.path.realpath(sys.argv[1]), sys.argv[2]
    if not os.path.isfile(report):
        sys.exit(f"error: {report}: no such report")
    browser = Browser()
    problems = []
    try:
        page = Page(browser)
        page.send("Page.navigate", {"url": "file://" + report})
        browser.wait_for("Page.loadEventFired", timeout=60)
        # Navigation start to the second frame after load: the charts drawn and painted.
        painted = page.eval("""new Promise(r => requestAnimationFrame(() =>
            requestAnimationFrame(() => r(performance.now()))))""")
        counts = page.eval(FIGURES)
        if counts["figures"] == 0 or counts["drawn"] != counts["figures"]:
            problems.append(f"{counts['drawn']} of {counts['figures']} figures drawn")
        if counts["live"] != counts["charts"]:
            problems.append(f"{counts['live']} of {counts['charts']} interactive charts drawn")
        zoom = None
        if counts["charts"]:
            box, after, hover, shown = zoom_and_hover(page)
            narrowed = after[0] > box["min"] and after[1] < box["max"] and after[1] > after[0]
            if not narrowed:
                problems.append(f"a drag did not zoom: {box['min']}..{box['max']} -> {after}")
            if not hover:
                problems.append("no tooltip under the cursor")
            if shown:
                problems.append("a click in the legend did not hide the series")
            zoom = f"zoom {box['min']:.0f}..{box['max']:.0f} s -> {after[0]:.0f}..{after[1]:.0f} s"
            # Back to the page as it opened, for the screenshot.
            page.eval("""(() => { const u = window.fsidCharts[0];
                (u.root.querySelectorAll('.u-legend .u-series')[1].querySelector('th')).click();
                window.fsidCharts.forEach(c => c.setScale('x', {min: c.data[0][0], max: c.data[0].at(-1)}));
                window.scrollTo(0, 0); })()""")
            page.mouse("mouseMoved", 0, 0)
        height = screenshot(page, shot)
        problems += [f"console: {e}" for e in page.errors()]
        print(f"{report}: {counts['drawn']}/{counts['figures']} figures, "
              f"{counts['live']}/{counts['charts']} charts drawn; {zoom or 'no chart'}; "
              f"painted {painted:.0f} ms after navigation; {os.path.getsize(report) / 1e6:.2f} MB; "
              f"screenshot {shot} ({height} px)")
    finally:
        browser.close()
    if problems:
        for p in problems:
            print(f"error: {report}: {p}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
