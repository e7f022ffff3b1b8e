"""`pregrasp view` in a real headless browser: Debian's Chromium loads the page the viewer serves on
localhost and its screenshot shows the scene drawn (the table, the red book, the robot)."""

import shutil
import socket
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest

from shared_tasks import TASKS

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    from pregrasp.pipeline import plan
    from pregrasp.planners.files import write_plan

    task = TASKS.get("book_01")
    r = plan(task, "pregrasp", seed=0)
    assert r.success, r.reason
    path = tmp_path_factory.mktemp("view") / "p.json"
    write_plan(r, path, scene=task.scene)
    return path


def test_the_viewer_timeline_follows_the_plan(plan_file):
    """The timeline's joint values are the plan's at every waypoint time, and a held segment
    carries the object (no pose of its own)."""
    import json

    from pregrasp.viz.viewer import PlanTimeline

    doc = json.loads(plan_file.read_text())
    tl = PlanTimeline(doc)
    for seg in doc["segments"]:
        every = max(1, len(seg["times"]) // 5)
        for t, q in zip(seg["times"][::every], seg["q"][::every], strict=True):
            i, qs, T = tl.at(t)
            np.testing.assert_allclose(qs[seg["group"]], q, atol=1e-9)  # the group that moves
            assert set(qs) == set(doc["groups"])  # and every other group where it is
            assert doc["segments"][i]["label"] == seg["label"]
            assert (T is None) == (seg["object"] == "held")


@pytest.mark.skipif(
    CHROMIUM is None, reason="Chromium is not installed (make test installs Debian's chromium)"
)
def test_pregrasp_view_serves_a_page_a_browser_draws(plan_file, tmp_path):
    import matplotlib.image

    port = _free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "pregrasp", "view", str(plan_file), "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _wait_for_line(server, "viewing", 180)  # printed once the scene is built and served
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10) as r:
            assert r.status == 200
        # the page builds the scene from the viewer's messages after it loads: on a busy machine a
        # screenshot can come before the book (virtual time runs ahead of the real websocket); up to
        # five, each given more virtual time and a real pause before it
        seen, img = [], np.zeros((0, 0, 3))  # img: the last screenshot (none if every browser hung)
        for attempt, budget in enumerate((15000, 30000, 60000, 60000, 90000)):
            if attempt:
                time.sleep(2.0 * attempt)
            shot = tmp_path / f"view_{attempt}.png"
            flags = [
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--enable-unsafe-swiftshader",
                "--use-angle=swiftshader",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={tmp_path / f'profile{attempt}'}",
                "--window-size=900,650",
                f"--virtual-time-budget={budget}",
                f"--screenshot={shot}",
            ]
            try:
                subprocess.run(
                    [CHROMIUM, *flags, f"http://127.0.0.1:{port}/"], capture_output=True, timeout=120
                )
            except subprocess.TimeoutExpired:  # the browser hung (seen once, loaded): try the next
                seen.append(("browser timed out", attempt))
                drawn = red = 0
                continue
            img = matplotlib.image.imread(str(shot))[..., :3]
            drawn, red = _drawn(img)
            seen.append((round(drawn, 3), red))
            if drawn > 0.05 and red > 50:
                break
    finally:
        server.terminate()
        server.wait(timeout=20)
    assert img.shape[:2] == (650, 900)
    assert drawn > 0.05, (seen, shot)
    assert red > 50, (seen, shot)


def _wait_for_line(proc, prefix: str, timeout: float) -> None:
    """Read the process's stdout until a line starts with ``prefix`` (fail after ``timeout`` s)."""
    import selectors
    import time

    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    deadline = time.time() + timeout
    while time.time() < deadline:
        if sel.select(timeout=1.0):
            line = proc.stdout.readline()
            if line.startswith(prefix):
                return
            if not line and proc.poll() is not None:
                break
    proc.kill()
    raise AssertionError(f"the viewer did not print {prefix!r}: {proc.communicate()[1][-500:]}")


def _drawn(img):
    """(fraction of the middle not background, red pixels there: the book). Red is red's dominance
    over green and blue, not their absolute level: software WebGL sometimes draws the scene's first
    frames lit paler (the book at (0.99, 0.66, 0.62) instead of its dark red; the shelf, the
    table and the cost field's colours stay within 0.11 of dominance)."""
    h, w, _ = img.shape
    middle = img[h // 5 : 4 * h // 5, w // 5 : 4 * w // 5]
    drawn = float((np.abs(middle - 1.0).sum(axis=2) > 0.1).mean())
    r, gb = middle[..., 0], middle[..., 1:].max(axis=2)
    red = int(((r > 0.6) & (r - gb > 0.25)).sum())
    return drawn, red
