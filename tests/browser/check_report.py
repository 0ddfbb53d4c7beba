"""Loads `report.html` pages in headless Chromium and checks them as a reader would see them.

For each page (a `dem2d report` of a run, sweep, trade-off or comparison folder) it checks that
Chromium loads it from the file with no console error, no exception and no failed load, and that
every SVG figure of the folder is on the page and decoded (its image has a size). With
`--screenshot FILE` it saves the first page's top, 1280 px wide.

Chromium is driven over the DevTools protocol through a pipe (`--remote-debugging-pipe`: fd 3
for commands, fd 4 for replies, each message JSON ended by a NUL byte), so that nothing but the
Python standard library is needed and no port is opened.

    python3 tests/browser/check_report.py runs/small/report.html [--screenshot shot.png]

Exit 0 when every page passes; 1, naming each failure, when one does not.
"""

import argparse
import base64
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

# Chromium as root in a closed network: no sandbox, nothing fetched in the background.
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--remote-debugging-pipe",
]


class Browser:
    """A headless Chromium and one page in it, spoken to over the protocol's pipe."""

    def __init__(self, executable, profile):
        commands_read, self.commands = os.pipe()
        self.replies, replies_write = os.pipe()

        def at_fds_3_and_4():
            # Moved above 4 first, so that neither dup2 closes the other's source.
            a, b = os.dup(commands_read), os.dup(replies_write)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.process = subprocess.Popen(
            [executable, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
            preexec_fn=at_fds_3_and_4,
            close_fds=False,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(commands_read)
        os.close(replies_write)
        self.buffer = b""
        self.next_id = 0
        self.events = []
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"
        ]

    def _message(self):
        while b"\0" not in self.buffer:
            chunk = os.read(self.replies, 1 << 16)
            if not chunk:
                raise RuntimeError("Chromium closed its protocol pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, params=None, session=None):
        """Sends a command; returns its result, keeping the events that came meanwhile."""
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.commands, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._message()
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def page(self, method, params=None):
        return self.call(method, params, self.session)

    def wait_for(self, method):
        """Waits for the page's event `method`, keeping the others."""
        for k, event in enumerate(self.events):
            if event.get("method") == method:
                return self.events.pop(k)
        while True:
            event = self._message()
            if event.get("method") == method:
                return event
            self.events.append(event)

    def close(self):
        try:
            self.call("Browser.close")
        except RuntimeError:
            pass
        self.process.wait(timeout=30)


def errors(events):
    """The console errors, exceptions and failed loads among `events`, as sentences."""
    found = []
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.exceptionThrown":
            details = params["exceptionDetails"]
            thrown = details.get("exception", {}).get("description", "")
            found.append(f"exception: {details.get('text')} {thrown}".strip())
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            found.append(f"console.{params['type']}: {params.get('args')}")
        elif method == "Log.entryAdded" and params["entry"].get("level") == "error":
            entry = params["entry"]
            found.append(f"{entry.get('source')}: {entry.get('text')} {entry.get('url', '')}")
        elif method == "Network.loadingFailed":
            found.append(f"failed load: {params.get('errorText')}")
    return found


def check(browser, page, screenshot=None):
    """The failures of `page` (a report.html), as sentences; none when it passes."""
    browser.events.clear()
    for domain in ("Runtime", "Log", "Page", "Network"):
        browser.page(f"{domain}.enable")
    browser.page(
        "Emulation.setDeviceMetricsOverride",
        {"width": 1280, "height": 1600, "deviceScaleFactor": 1, "mobile": False},
    )
    browser.page("Page.navigate", {"url": page.resolve().as_uri()})
    browser.wait_for("Page.loadEventFired")
    shown = browser.page(
        "Runtime.evaluate",
        {
            "expression": "JSON.stringify({title: document.title, headings: "
            "Array.from(document.querySelectorAll('h2'), h => h.textContent), "
            "figures: Array.from(document.images, i => "
            "({name: i.alt, decoded: i.complete && i.naturalWidth > 0}))})",
            "returnByValue": True,
        },
    )
    shown = json.loads(shown["result"]["value"])
    failures = [f"{page}: {e}" for e in errors(browser.events)]
    expected = sorted(p.name for p in page.parent.glob("*.svg"))
    on_page = [f["name"] for f in shown["figures"]]
    if sorted(on_page) != expected:
        failures.append(f"{page}: figures on the page {on_page}, in the folder {expected}")
    failures += [f"{page}: {f['name']} is not decoded" for f in shown["figures"] if not f["decoded"]]
    if not shown["title"]:
        failures.append(f"{page}: no title")
    if screenshot:
        image = browser.page("Page.captureScreenshot", {"format": "png"})["data"]
        pathlib.Path(screenshot).write_bytes(base64.b64decode(image))
    decoded = sum(f["decoded"] for f in shown["figures"])
    print(
        f"{page}: {decoded} of {len(expected)} figures decoded, sections {', '.join(shown['headings'])}"
        + (f"; {len(failures)} failures" if failures else "; no console error")
    )
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("pages", nargs="+", type=pathlib.Path)
    parser.add_argument("--screenshot", type=pathlib.Path)
    parser.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as profile:
        browser = Browser(args.chromium, profile)
        try:
            failures = []
            for k, page in enumerate(args.pages):
                failures += check(browser, page, args.screenshot if k == 0 else None)
        finally:
            browser.close()
    for failure in failures:
        print(failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
