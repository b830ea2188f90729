"""The viewer page in a real browser: headless Chromium (Debian's package, driven by selenium
through Debian's chromedriver) opens the file with the network off and the page must load
without a script error, hold its frames and shapes, move the arm when the slider steps, play and
pause, and draw the scene (screenshot pixels).

``scripts/test.sh`` installs chromium and chromium-driver when they are missing. Elsewhere the
tests are skipped without them, except under CI (``CI`` set), where they fail.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import time
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import pytest

import rnnik
from rnnik import viewer

from test_viewer import FakeTrajectory, all_shapes

# plotly (the viewer extra) is in python/requirements-dev.txt: without it these tests fail, not skip.
import plotly  # noqa: E402,F401

CHROMEDRIVER = "/usr/bin/chromedriver"
LOAD_TIMEOUT_S = 60.0

# Collects uncaught errors and rejected promises from the first line of the page on.
ERROR_HOOK = """
window.__pageErrors = [];
window.addEventListener("error", function (e) { window.__pageErrors.push(String(e.message || e)); });
window.addEventListener("unhandledrejection", function (e) { window.__pageErrors.push(String(e.reason)); });
"""


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    binary = _chromium()
    problem = None
    if binary is None or not os.path.exists(CHROMEDRIVER):
        problem = "chromium and chromium-driver are not installed (scripts/test.sh installs them)"
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        problem = "selenium is not installed (python/requirements-dev.txt)"
    if problem is not None:
        if os.environ.get("CI"):
            pytest.fail(problem)
        pytest.skip(problem)
    options = webdriver.ChromeOptions()
    options.binary_location = binary
    for argument in (
        "--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1500,1000",
        # WebGL without a GPU.
        "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
        # No network: every request would go to a closed port, and none but file: is expected.
        "--proxy-server=127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
        "--disable-background-networking", "--disable-component-update", "--no-first-run",
    ):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    # The driver is Debian's, named explicitly, so selenium never looks for one to download.
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=options)
    driver.set_script_timeout(30)
    driver.execute_cdp_cmd("Network.enable", {})
    driver.execute_cdp_cmd("Network.emulateNetworkConditions",
                           {"offline": True, "latency": 0, "downloadThroughput": 0, "uploadThroughput": 0})
    driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": ERROR_HOOK})
    try:
        yield driver
    finally:
        driver.quit()


def wait_for(condition: Callable[[], Any], timeout: float, what: str) -> Any:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def open_page(driver: Any, path: Path) -> dict[str, Any]:
    """Loads the page and waits for it; returns what the load logged."""
    driver.get_log("browser")
    driver.get_log("performance")
    driver.get(path.resolve().as_uri())
    wait_for(lambda: driver.execute_script(
        "var r = document.getElementById('rnnik-viewer'); return r && r.dataset.ready === 'true';"),
        LOAD_TIMEOUT_S, "the page to be ready")
    requests = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message.get("method") == "Network.requestWillBeSent":
            requests.append(message["params"]["request"]["url"])
    return {"console": driver.get_log("browser"), "requests": requests,
            "errors": driver.execute_script("return window.__pageErrors;")}


def current(driver: Any) -> int:
    return int(driver.execute_script("return window.rnnikViewer.current();"))


def arm_points(driver: Any) -> np.ndarray:
    points = driver.execute_script("return window.rnnikViewer.armPoints();")
    return np.column_stack([points["x"], points["y"], points["z"]]).astype(np.float64)


def expected_arm(robot: rnnik.Robot, q: np.ndarray) -> np.ndarray:
    segments = robot.link_segments(q)
    return np.vstack([segments[0, 0], segments[:, 1]])


@pytest.fixture(scope="module")
def circle_page(tmp_path_factory: pytest.TempPathFactory, circle: Any) -> tuple[Path, Any]:
    solver = rnnik.Solver(circle.robot, obstacles=circle.obstacles, safety_margin=circle.safety_margin)
    traj = solver.track(circle.waypoints, circle.q0, dt=circle.dt)
    path = tmp_path_factory.mktemp("viewer") / "circle.html"
    viewer.write_html(path, circle.robot, traj, circle.obstacles, title="circle",
                      safety_margin=circle.safety_margin, waypoints=circle.waypoints)
    return path, traj


@pytest.fixture(scope="module")
def circle_loaded(browser: Any, circle_page: tuple[Path, Any]) -> dict[str, Any]:
    return open_page(browser, circle_page[0])


def test_page_loads_offline_without_script_errors(circle_loaded: dict[str, Any]) -> None:
    assert circle_loaded["errors"] == []
    severe = [e for e in circle_loaded["console"] if e["level"] == "SEVERE"]
    assert severe == []
    assert circle_loaded["requests"], "the performance log recorded no request at all"
    assert all(url.startswith(("file:", "data:", "blob:")) for url in circle_loaded["requests"]), \
        circle_loaded["requests"]


def test_page_holds_its_frames_and_shapes(browser: Any, circle_loaded: dict[str, Any]) -> None:
    counts = browser.execute_script("""
        var v = window.rnnikViewer, gd = document.getElementById(v.graphDiv);
        var root = document.getElementById('rnnik-viewer');
        return {frames: v.frames, shapes: v.shapes, links: v.links,
                plotlyFrames: gd._transitionData._frames.length,
                meshes: gd.data.filter(function (t) { return t.type === 'mesh3d'; }).length,
                steps: gd._fullLayout.sliders[0].steps.length,
                attributeFrames: root.dataset.frames, attributeShapes: root.dataset.shapes,
                webgl: !!document.querySelector('#scene canvas')};
    """)
    assert counts == {"frames": 100, "shapes": 1, "links": 3, "plotlyFrames": 100, "meshes": 1, "steps": 100,
                      "attributeFrames": "100", "attributeShapes": "1", "webgl": True}


def test_stepping_the_slider_moves_the_arm(browser: Any, circle_loaded: dict[str, Any], circle: Any,
                                           circle_page: tuple[Path, Any]) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    traj = circle_page[1]
    browser.execute_script("return window.rnnikViewer.show(0);")
    wait_for(lambda: current(browser) == 0, 5, "waypoint 0")
    before = arm_points(browser)
    np.testing.assert_allclose(before, expected_arm(circle.robot, traj.q[0]), atol=1e-6)
    # A real click on the slider's rail, 70 % of the way along.
    rail = browser.find_element(By.CSS_SELECTOR, ".slider-rail-touch-rect")
    width = rail.rect["width"]
    ActionChains(browser).move_to_element_with_offset(rail, int(0.2 * width), 0).click().perform()
    k = wait_for(lambda: current(browser), 10, "the slider to move")
    assert 60 <= k <= 80
    wait_for(lambda: not np.allclose(arm_points(browser), before), 10, "the arm to move")
    after = arm_points(browser)
    np.testing.assert_allclose(after, expected_arm(circle.robot, traj.q[k]), atol=1e-6)
    assert np.max(np.abs(after - before)) > 0.05  # m: the arm moved, not just round-off
    assert browser.execute_script("return document.getElementById('rnnik-plot')._fullLayout.sliders[0].active;") == k
    panel = browser.find_element(By.ID, "rnnik-status").text
    assert f"waypoint: {k} / 99" in panel and "converged" in panel
    assert browser.find_element(By.ID, "rnnik-viewer").get_attribute("data-current") == str(k)


def test_play_pause_and_step(browser: Any, circle_loaded: dict[str, Any]) -> None:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    browser.execute_script("return window.rnnikViewer.show(10);")
    wait_for(lambda: current(browser) == 10, 5, "waypoint 10")
    # A slow speed (1 s a frame), so that the software renderer leaves the page time to answer.
    Select(browser.find_element(By.ID, "rnnik-speed")).select_by_value("0.1")
    play = browser.find_element(By.ID, "rnnik-play")
    play.click()
    assert "pause" in play.text
    wait_for(lambda: current(browser) >= 12, 20, "playing to move on")
    play.click()  # pause
    assert "play" in play.text
    stopped = current(browser)
    time.sleep(2.5)  # two and a half frames: playing would have moved on
    assert current(browser) - stopped <= 1
    held = current(browser)
    browser.find_element(By.ID, "rnnik-forward").click()
    wait_for(lambda: current(browser) == held + 1, 5, "the next waypoint")
    browser.find_element(By.ID, "rnnik-last").click()
    wait_for(lambda: current(browser) == 99, 5, "the last waypoint")


def _scene_pixels(browser: Any, path: Path) -> np.ndarray:
    import matplotlib.image

    png = browser.get_screenshot_as_png()
    path.write_bytes(png)
    image = matplotlib.image.imread(io.BytesIO(png), format="png")[:, :, :3]
    box = browser.execute_script("return document.querySelector('#scene').getBoundingClientRect().toJSON();")
    ratio = browser.execute_script("return window.devicePixelRatio;")
    top, left = int(box["top"] * ratio), int(box["left"] * ratio)
    bottom, right = int(box["bottom"] * ratio), int(box["right"] * ratio)
    return np.asarray(image[top:bottom, left:right] * 255.0, dtype=np.float64)


def test_screenshot_shows_the_arm_and_the_obstacle(browser: Any, circle_loaded: dict[str, Any],
                                                    tmp_path_factory: pytest.TempPathFactory) -> None:
    out = tmp_path_factory.mktemp("screens")
    counts = {}
    scenes = {}
    for k in (0, 70):
        browser.execute_script(f"return window.rnnikViewer.show({k});")
        wait_for(lambda: current(browser) == k, 5, f"waypoint {k}")
        wait_for(lambda: browser.execute_script(
            "return document.getElementById('rnnik-plot')._fullLayout.sliders[0].active;") == k, 5,
            "the slider to follow")
        time.sleep(0.5)  # let the WebGL canvas draw the frame
        pixels = _scene_pixels(browser, out / f"circle_{k}.png")
        r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
        counts[k] = {
            # The translucent red sphere over the light background.
            "obstacle": int(np.count_nonzero((r > 150) & (r - g > 50) & (r - b > 50))),
            # The dark blue arm links (not the cyan flange path: its green is high).
            "arm": int(np.count_nonzero((b > 110) & (b - r > 60) & (r < 90) & (g < 140))),
        }
        scenes[k] = pixels
    for k, count in counts.items():
        assert count["obstacle"] > 3000, (k, count)  # about 7100
        assert count["arm"] > 600, (k, count)  # about 1800 at 1500 x 1000
    changed = np.count_nonzero(np.abs(scenes[0] - scenes[70]).sum(axis=-1) > 60)
    assert changed > 1500, changed  # the arm is drawn somewhere else


def test_flagged_page_with_every_shape(browser: Any, tmp_path: Path, circle: Any,
                                       circle_page: tuple[Path, Any]) -> None:
    from selenium.webdriver.common.by import By

    traj = circle_page[1]
    status = list(traj.status)
    status[5] = "step_cap"
    swept = ["clear"] * 100
    swept[70] = "contact"
    fake = FakeTrajectory(traj, status=status, swept_status=swept)
    robot = circle.robot.with_link_radius(0.03)
    path = viewer.write_html(tmp_path / "shapes.html", robot, fake, all_shapes(), safety_margin=0.01,
                             self_margin=0.01)
    loaded = open_page(browser, path)
    assert loaded["errors"] == [] and [e for e in loaded["console"] if e["level"] == "SEVERE"] == []
    counts = browser.execute_script("""
        var v = window.rnnikViewer, gd = document.getElementById(v.graphDiv);
        return {shapes: v.shapes, kinds: v.shapeKinds, flagged: v.flagged, fields: v.fields.sort(),
                meshes: gd.data.filter(function (t) { return t.type === 'mesh3d'; }).length,
                capsules: v.traces.capsules !== null};
    """)
    assert counts["shapes"] == 7 and counts["meshes"] == 8 and counts["capsules"]  # 7 shapes + the link capsules
    assert counts["kinds"] == ["Sphere", "Capsule", "HalfSpace", "Box", "Cylinder", "ConvexHull", "TriMesh"]
    assert counts["flagged"] == {"notConverged": [5], "margin": [], "selfMargin": [], "swept": [70]}
    # Every optional field: the fake keeps all of the real trajectory's diagnostics.
    assert counts["fields"] == sorted(viewer.OPTIONAL_FIELDS)
    browser.find_element(By.CSS_SELECTOR, '[data-waypoint="5"]').click()
    wait_for(lambda: current(browser) == 5, 5, "the flagged waypoint")
    panel = browser.find_element(By.ID, "rnnik-status").text
    for text in ("step_cap", "orientation error", "clearance to itself", "swept bound", "flagged: not converged"):
        assert text in panel, (text, panel)
    before = arm_points(browser)
    browser.find_element(By.CSS_SELECTOR, '[data-waypoint="70"]').click()
    wait_for(lambda: current(browser) == 70, 5, "the swept-flagged waypoint")
    assert "contact" in browser.find_element(By.ID, "rnnik-status").text
    assert not np.allclose(arm_points(browser), before)


def _in_viewport(browser: Any, width: int, height: int, path: Path) -> dict[str, Any]:
    """Opens ``path`` in a viewport of ``width`` x ``height`` CSS pixels and returns the slider
    rail's and the scene's boxes and the viewport's size."""
    browser.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
    try:
        loaded = open_page(browser, path)
        assert loaded["errors"] == [], loaded["errors"]
        return browser.execute_script("""
            function box(selector) { return document.querySelector(selector).getBoundingClientRect().toJSON(); }
            return {rail: box('.slider-rail-touch-rect'), plot: box('#rnnik-plot'), charts: box('#rnnik-charts'),
                    width: window.innerWidth, height: window.innerHeight, scrollY: window.scrollY};
        """)
    finally:
        browser.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})


@pytest.mark.parametrize("page", ["circle", "flagged"])
def test_time_slider_is_on_screen_in_a_1200_by_800_window(browser: Any, tmp_path: Path, circle: Any,
                                                           circle_page: tuple[Path, Any], page: str) -> None:
    path = circle_page[0]
    if page == "flagged":
        # Sixty flagged waypoints: the longest header the page has (a row of buttons).
        traj = circle_page[1]
        fake = FakeTrajectory(traj, status=["step_cap"] * 70 + ["converged"] * 30)
        path = viewer.write_html(tmp_path / "flagged.html", circle.robot, fake, circle.obstacles, safety_margin=0.01)
    boxes = _in_viewport(browser, 1200, 800, path)
    assert (boxes["width"], boxes["height"], boxes["scrollY"]) == (1200, 800, 0)
    rail = boxes["rail"]
    print(f"{page}: slider rail {rail['top']:.0f}-{rail['bottom']:.0f} px in an 800 px high window; "
          f"scene {boxes['plot']['top']:.0f}-{boxes['plot']['bottom']:.0f} px")
    assert 0 <= rail["top"] and rail["bottom"] <= 800 and rail["width"] > 300
    assert boxes["plot"]["bottom"] <= 800 and boxes["plot"]["height"] >= 360
    assert boxes["charts"]["bottom"] <= 800


def test_a_name_that_opens_a_comment_and_a_script_cannot_break_the_page(browser: Any, tmp_path: Path,
                                                                         circle: Any,
                                                                         circle_page: tuple[Path, Any]) -> None:
    from test_viewer import shape

    name = "<!--<script>alert(1)</script>"
    shapes = [shape("Sphere", center=[0.6, 0.0, 0.5], radius=0.1, name=name)]
    path = viewer.write_html(tmp_path / "name.html", circle.robot, circle_page[1], shapes, title=name)
    loaded = open_page(browser, path)
    assert loaded["errors"] == [] and [e for e in loaded["console"] if e["level"] == "SEVERE"] == []
    held = browser.execute_script("return [window.rnnikViewer.shapeNames, document.title, "
                                  "document.querySelectorAll('script').length];")
    assert held[0] == [name] and held[1] == name and held[2] == 6  # 3 JSON, the config, plotly.js, the page's


def test_link_bodies_move_with_the_frames(browser: Any, tmp_path: Path) -> None:
    """The Panda's hulls: one mesh drawn with its faces once; stepping a frame moves its
    vertices to that waypoint's bodies and keeps the faces."""
    from rnnik import _geometry

    from test_viewer import panda_line

    poses, traj = panda_line()
    robot = rnnik.Robot.panda(collision="hulls")
    path = viewer.write_html(tmp_path / "panda.html", robot, traj, waypoints=poses)
    loaded = open_page(browser, path)
    assert loaded["errors"] == [] and [e for e in loaded["console"] if e["level"] == "SEVERE"] == []
    read = """
        var v = window.rnnikViewer, gd = document.getElementById(v.graphDiv), t = gd.data[v.traces.bodies];
        return {bodies: v.bodies, geometry: v.bodyGeometry, frames: gd._transitionData._frames.length,
                meshes: gd.data.filter(function (t) { return t.type === 'mesh3d'; }).length,
                x: Array.from(t.x), y: Array.from(t.y), z: Array.from(t.z), faces: t.i.length,
                shownFaces: gd._fullData[v.traces.bodies].i.length};
    """
    for k in (4, 0, 2):
        browser.execute_script(f"return window.rnnikViewer.show({k});")
        wait_for(lambda: current(browser) == k, 5, f"waypoint {k}")
        expected = _geometry.merge_meshes(_geometry.link_body_meshes(robot, traj.q[k]))
        state = wait_for(lambda: (lambda s: s if np.allclose(s["x"], expected.vertices[:, 0], atol=1e-6) else None)(
            browser.execute_script(read)), 10, f"the bodies at waypoint {k}")
        assert (state["bodies"], state["geometry"], state["frames"], state["meshes"]) == (11, "hulls", 5, 1)
        assert state["faces"] == state["shownFaces"] == len(expected.faces) == 2680
        points = np.column_stack([state["x"], state["y"], state["z"]])
        np.testing.assert_allclose(points, expected.vertices, atol=1e-6)
        np.testing.assert_allclose(arm_points(browser), expected_arm(robot, traj.q[k]), atol=1e-6)
