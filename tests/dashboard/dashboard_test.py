#!/usr/bin/env python3
"""The dashboard in a real browser against a live rfgraspd on the simulated cell.

Starts rfgraspd on configs/cells/sim-default.yaml (a free port, a temporary data folder, an auth
file) and headless Chromium (tests/dashboard/cdp.py: the DevTools protocol over a WebSocket,
stdlib only), then works the page as an operator would: gives the token the page asks for,
takes an inventory from its form, retrieves a tag GET /v1/tags names from the retrieve form and
waits until the page shows every phase the task went through and its success, presses the
e-stop and sees the cell stopped, cancels a task the stopped cell holds, presses reset, reloads a plugin and sees a refused reload's
problem detail. Uncaught exceptions, console errors and failed loads of the page's own files
fail the test (the API's documented 401 and 404 answers the page handles are allowed).
Screenshots of each state go to --artifacts.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, str(Path(__file__).resolve().parent))
from cdp import Browser, BrowserMissing, find_chromium  # noqa: E402

VIEWER, OPERATOR, ADMIN = "viewer-token-dash1", "operator-token-dash1", "admin-token-dash1"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Daemon:
    def __init__(self, binary: str, source: Path, dashboard: Path, folder: Path) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        (folder / "auth.yaml").write_text(
            "tokens:\n"
            f"  - {{name: viewer, token: {VIEWER}, role: viewer}}\n"
            f"  - {{name: operator, token: {OPERATOR}, role: operator}}\n"
            f"  - {{name: admin, token: {ADMIN}, role: admin}}\n")
        self.log_path = folder / "daemon.log"
        self.log = open(self.log_path, "w")
        self.process = subprocess.Popen(
            [binary, "--config", str(source / "configs" / "cells" / "sim-default.yaml"),
             "--listen", f"127.0.0.1:{self.port}", "--data-dir", str(folder / "data"),
             "--auth", str(folder / "auth.yaml"), "--dashboard-dir", str(dashboard)],
            stdout=self.log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 90
        while True:
            if self.process.poll() is not None:
                raise RuntimeError(f"rfgraspd exited ({self.process.returncode}):\n{self.tail()}")
            try:
                with urllib.request.urlopen(self.url + "/readyz", timeout=2) as r:
                    if r.status == 200:
                        return
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"rfgraspd not ready within 90 s:\n{self.tail()}")
            time.sleep(0.2)

    def get(self, path: str, token: str = VIEWER):
        req = urllib.request.Request(self.url + path, headers={"Authorization": f"Bearer {token}"})
        with urllib.request.urlopen(req, timeout=10) as r:
            return json.load(r)

    def tail(self, lines: int = 30) -> str:
        return "".join(self.log_path.read_text().splitlines(True)[-lines:])

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()


def text(b: Browser, selector: str) -> str:
    return b.evaluate(f"document.querySelector({json.dumps(selector)})?.textContent ?? ''")


def page_problems(b: Browser, base_url: str) -> list[str]:
    """What the page raised that it should not have."""
    out = []
    for e in b.exceptions:
        desc = e.get("exception", {}).get("description") or e.get("text")
        out.append(f"uncaught exception: {desc}")
    for c in b.console:
        if c.get("type") in ("error", "assert"):
            args = " ".join(str(a.get("value", a.get("description", ""))) for a in c["args"])
            out.append(f"console.{c['type']}: {args}")
    for entry in b.log_entries:
        if entry.get("level") != "error":
            continue
        url = entry.get("url", "")
        # The API answers the page handles: 401 (it asks for a token), 404 (no tags or no
        # camera frame yet; the page shows the detail). Anything else is a problem, a failed
        # load of one of the page's own files above all.
        if entry.get("source") == "network" and url.startswith(base_url + "/v1/"):
            continue
        out.append(f"log {entry.get('source')}: {entry.get('text')} {url}")
    return out


def run(args: argparse.Namespace) -> int:
    try:
        find_chromium()  # before anything starts: a missing browser fails, never skips
    except BrowserMissing as e:
        print(f"dashboard test: {e}")
        return 1
    artifacts = Path(args.artifacts)
    artifacts.mkdir(parents=True, exist_ok=True)
    for old in artifacts.glob("*.png"):
        old.unlink()
    started = time.monotonic()
    shots: list[str] = []

    def shot(b: Browser, name: str) -> None:
        b.screenshot(artifacts / f"{name}.png")
        shots.append(name)

    with tempfile.TemporaryDirectory(prefix="rfgrasp-dashboard-") as tmp:
        daemon = Daemon(args.daemon, Path(args.source), Path(args.dashboard), Path(tmp))
        browser = None
        try:
            browser = Browser()
            b = browser
            b.navigate(daemon.url + "/")
            # --auth: the page's first API call answers 401 and the page asks for a token.
            b.wait_for("document.getElementById('token-dialog')?.open", 30, "the token dialog")
            shot(b, "01-token-dialog")
            b.type_into("#token-input", ADMIN)
            b.click("#token-submit")
            b.wait_for("window.rfgraspDashboard?.ready && "
                       "document.getElementById('stream-status').dataset.state === 'live' && "
                       "document.getElementById('cell-mode').textContent === 'idle'",
                       30, "the cell idle with the event stream live")
            b.wait_for("document.querySelectorAll('#plugin-slots .slot').length === 2", 10,
                       "both plugin slots")
            stored = b.evaluate("sessionStorage.getItem('rfgrasp.token')")
            assert stored == ADMIN, f"the token kept in sessionStorage is {stored!r}"
            # The e-stop is always there, at the top right, red.
            box = b.evaluate("(() => { const r = document.getElementById('estop-button')"
                             ".getBoundingClientRect(); return [r.right, r.top, innerWidth,"
                             " getComputedStyle(document.getElementById('estop-button'))"
                             ".backgroundColor]; })()")
            assert box[2] - box[0] < 40 and box[1] < 30, f"the e-stop is not top right: {box}"
            assert box[3] == "rgb(220, 38, 38)", f"the e-stop is {box[3]}, not red"
            assert "no decision artifacts yet" in text(b, "#panel-artifacts")
            shot(b, "02-idle")

            # Inventory from the page's form; the tags panel fills from GET /v1/tags.
            b.click("#inventory-submit")
            b.wait_for("document.querySelectorAll('#tag-rows tr').length > 0", 120,
                       "the inventory's tags")
            tags = daemon.get("/v1/tags")["tags"]
            shown = b.evaluate("[...document.querySelectorAll('#tag-rows tr')]"
                               ".map(r => r.dataset.epc)")
            assert sorted(shown) == sorted(t["epc"] for t in tags), (shown, tags)
            b.wait_for(f"document.querySelectorAll('#topview .tag').length === {len(tags)}", 10,
                       "a top-view ellipse per tag")
            shot(b, "03-inventory")

            # A retrieve of the first tag, from the retrieve form.
            epc = tags[0]["epc"]
            b.type_into("#retrieve-epc", epc)
            b.click("#retrieve-submit")
            seen_running = False
            seen = []
            deadline = time.monotonic() + 240
            while True:
                # One read of both: the page may switch tasks between two.
                state, summary = b.evaluate(
                    "[document.getElementById('task-state')?.textContent ?? '',"
                    " document.getElementById('task-summary').textContent]")
                if not seen or seen[-1] != summary:
                    seen.append(summary)
                if state == "running" and epc in summary and not seen_running:
                    seen_running = True
                    shot(b, "04-retrieve-running")
                if state in ("succeeded", "failed", "canceled", "interrupted") and epc in summary:
                    break
                if time.monotonic() > deadline:
                    raise TimeoutError(f"the retrieve did not finish on the page: {summary!r}")
                time.sleep(0.1)
            print("the task's summary on the page:\n  " + "\n  ".join(seen))
            task_id = b.evaluate("document.querySelector('#task-summary strong').textContent")
            task = daemon.get(f"/v1/tasks/{task_id}")
            assert task["state"] == "succeeded", f"the retrieve {task['state']}: {task}"
            assert state == "succeeded", f"the page shows {state}"
            # Every phase the task went through, in order, then its success.
            b.wait_for("document.querySelector('#timeline .final.succeeded') !== null", 10,
                       "the timeline's success")
            wanted = [p["phase"] for p in task["report"]["phases"]]
            timeline = b.evaluate("[...document.querySelectorAll('#timeline li')]"
                                  ".map(li => li.dataset.phase)")
            assert timeline == wanted + ["succeeded"], f"timeline {timeline}, task {wanted}"
            for phase in ("localizing", "grasping", "verifying", "placing"):
                assert phase in timeline, f"no {phase} on the page: {timeline}"
            # The top view: the task's fix of the tag and its grasp attempts.
            fixes = b.evaluate(f"document.querySelectorAll('#topview .fix[data-epc=\"{epc}\"]')"
                               ".length")
            grasps = b.evaluate("document.querySelectorAll('#topview .grasp').length")
            assert fixes == 1, f"{fixes} fixes of {epc} on the top view"
            assert grasps == task["report"]["grasp_attempts"], (grasps, task["report"])
            assert b.evaluate("document.querySelector('#topview .grasp.success') !== null")
            # An exploration planned against the tag's region (RF guidance always has one: a
            # cluster holding the tag or the fix's own Gaussian): the top view draws it.
            regions = b.evaluate("document.querySelectorAll('#topview .region').length")
            tag_regions = b.evaluate("document.querySelectorAll('#topview .region.tag').length")
            path = b.evaluate("document.querySelectorAll('#topview .camera-path').length")
            print(f"top view: {regions} occluded regions ({tag_regions} with the tag), "
                  f"{path} planned camera path")
            if "exploring" in timeline:
                assert tag_regions >= 1, "no tag region on the top view after an exploration"
            # The camera panel shows the newest frame at the camera's size.
            size = b.wait_for("(() => { const i = document.getElementById('camera-img');"
                              " return !i.hidden && i.naturalWidth ? [i.naturalWidth,"
                              " i.naturalHeight] : null; })()", 15, "the camera's frame")
            assert size == [640, 480], f"the camera frame is {size}"
            shot(b, "05-retrieve-succeeded")

            # E-stop: the cell shows it; then reset.
            b.click("#estop-button")
            b.wait_for("document.getElementById('cell-mode').textContent === 'estop'", 10,
                       "the e-stop")
            assert daemon.get("/v1/cell")["mode"] == "estop"
            assert "e-stop pressed on the dashboard" in text(b, "#cell-fault")
            shot(b, "06-estop")
            # The stopped cell holds its queue: an inventory submitted now waits, and is
            # canceled from its row.
            b.click("#inventory-submit")
            held = b.wait_for("document.querySelector('#task-rows button[data-cancel]')"
                              "?.dataset.cancel", 10, "the held task's cancel button")
            b.click(f"#task-rows button[data-cancel='{held}']")
            b.wait_for(f"document.querySelector('#task-rows tr[data-task=\"{held}\"] .state')"
                       "?.textContent === 'canceled'", 10, "the held task canceled")
            assert daemon.get(f"/v1/tasks/{held}")["state"] == "canceled"
            b.click("#reset-button")
            b.wait_for("document.getElementById('cell-mode').textContent === 'idle'", 10,
                       "the cell idle after the reset")
            assert daemon.get("/v1/cell")["mode"] == "idle"
            shot(b, "07-reset")

            # Plugin reloads: the configured file, then one outside the plugin folder, whose
            # problem the page shows with its detail.
            swaps = len(daemon.get("/v1/plugins")["swaps"])
            b.click("[data-reload='planner']")
            b.wait_for("document.querySelector('#messages .msg.info .title')?.textContent"
                       ".startsWith('planner: planner_rf_gbsp')", 60, "the planner reloaded")
            assert len(daemon.get("/v1/plugins")["swaps"]) == swaps + 1
            b.type_into("[data-reload-path='planner']", "/etc/passwd")
            b.click("[data-reload='planner']")
            detail = b.wait_for("document.querySelector('#messages .msg.error .detail')"
                                "?.textContent", 30, "the refused reload's problem")
            assert "plugin folder" in detail, f"the problem shown: {detail!r}"
            shot(b, "08-problem")

            problems = page_problems(b, daemon.url)
            if problems:
                print("the page raised:\n  " + "\n  ".join(problems))
                return 1
            handled = [e for e in b.log_entries if e.get("level") == "error"]
            print(f"the page: no exceptions, no console errors; {len(handled)} API answers it "
                  "handled (401 before the token, 404 before the inventory and the first frame)")
        except Exception as e:
            print(f"dashboard test failed: {e!r}")
            if browser is not None:
                try:
                    shot(browser, "99-failure")
                except Exception:  # the browser may be gone; the daemon's log says more
                    pass
                for p in page_problems(browser, daemon.url):
                    print(f"  page: {p}")
            print("daemon log (tail):\n" + daemon.tail())
            return 1
        finally:
            if browser is not None:
                browser.close()
            daemon.stop()
    print(f"dashboard test: passed in {time.monotonic() - started:.1f} s; screenshots in "
          f"{artifacts}: {', '.join(shots)}")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--daemon", required=True, help="the rfgraspd binary")
    ap.add_argument("--source", required=True, help="the repository root")
    ap.add_argument("--dashboard", help="the dashboard's folder (default: SOURCE/dashboard)")
    ap.add_argument("--artifacts", required=True, help="where the screenshots go")
    args = ap.parse_args()
    args.dashboard = args.dashboard or os.path.join(args.source, "dashboard")
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
