"""The viewer's page in headless Chromium (Debian's chromium and chromium-driver, driven by
selenium; tools/setup.sh installs them, so a missing browser fails here, it is not skipped):
dragging the mouse orbits, dragging on the gizmo moves the light, picking a preset restyles,
and each picture the page shows is the picture the API renders for the page's state; no
console error appears; a wrong token gets no page."""

from __future__ import annotations

import base64
import math
import shutil
import time

import numpy as np
import pytest
from viewer_harness import ServerThread, decode

from vkhatch.app.viewer.state import ViewSource
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.camera import camera_toward
from vkhatch.model.light import Light
from vkhatch.model.presets import PRESETS
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.rendering.renderer import Renderer

CHROMIUM, DRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
SIZE = (160, 90)


@pytest.fixture(scope="module")
def server():
    served = ServerThread(ViewSource(None, []), size=SIZE)
    yield served
    served.close()


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    for path in (CHROMIUM, DRIVER):
        assert shutil.which(path), f"{path} is missing: tools/setup.sh installs chromium and chromium-driver"
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1000,700", "--disable-extensions"):  # fmt: skip
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    driver.set_page_load_timeout(30)
    driver.set_script_timeout(30)
    yield driver
    driver.quit()


def rest_frame(driver, timeout: float = 30.0) -> dict:
    """Wait for the page to show the PNG of its newest request; the page's view of it."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        view = driver.execute_script(
            "const v = window.vkhatchView; if (!v || !v.last) return null;"
            "return {id: v.last.id, format: v.last.format, requested: v.requested, state: v.state, errors: v.errors,"
            " reran: v.last.reran, history: v.history};"
        )
        if view and view["errors"]:
            raise AssertionError(f"the page got errors: {view['errors']}")
        if view and view["id"] == view["requested"] and view["format"] == "png":
            return view
        time.sleep(0.05)
    raise AssertionError(f"no rest frame within {timeout} s: {view}")


def shown_picture(driver) -> np.ndarray:
    encoded = driver.execute_script(
        "const bytes = new Uint8Array(window.vkhatchView.pictureBytes); let s = '';"
        "for (let i = 0; i < bytes.length; i++) s += String.fromCharCode(bytes[i]); return btoa(s);"
    )
    return decode(base64.b64decode(encoded))


def api_picture(state: dict, style) -> np.ndarray:
    """What the API renders for a page's state, built here from the model's own pieces."""
    mesh = load_mesh(None)
    obj = SceneObject(mesh=mesh, style=style)
    bounds = Scene(objects=(obj,)).bounds
    center, radius = bounds.mean(axis=0), float(np.linalg.norm(bounds[1] - bounds[0]) / 2)
    camera = camera_toward(tuple(state["camera"]["eye"]), tuple(state["camera"]["target"]), center, radius,
                           fov=state["camera"]["fov"])  # fmt: skip
    light = Light(direction=tuple(state["light"]["direction"]), intensity=state["light"]["intensity"])
    with Renderer(tuple(state["size"])) as renderer:
        renderer.set_scene(Scene(objects=(obj,), lights=(light,), camera=camera))
        return renderer.render()


def severe_console_messages(driver) -> list[str]:
    return [entry["message"] for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]


def azimuth(state: dict) -> float:
    eye, target = np.array(state["camera"]["eye"]), np.array(state["camera"]["target"])
    offset = eye - target
    return math.atan2(offset[0], offset[2])


def test_page_orbits_relights_and_restyles_as_the_api_renders(server, browser):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    browser.get(server.url)
    first = rest_frame(browser)
    assert first["reran"] == "raster and compute"
    pictures = [shown_picture(browser)]
    assert pictures[0].shape == (SIZE[1], SIZE[0], 3)
    np.testing.assert_array_equal(pictures[0], api_picture(first["state"], PRESETS["hatch"]))

    # Orbit: drag the picture to the left; the camera turns about the target.
    picture = browser.find_element(By.ID, "picture")
    ActionChains(browser).move_to_element(picture).click_and_hold().move_by_offset(-30, 0).pause(0.1)\
        .move_by_offset(-30, 10).release().perform()  # fmt: skip
    orbited = rest_frame(browser)
    turned = (azimuth(orbited["state"]) - azimuth(first["state"]) + math.pi) % (2 * math.pi) - math.pi
    assert turned > 0.3, turned  # 60 pixels at 0.01 rad each, leftward: a positive turn
    assert "raster and compute" in orbited["history"][len(first["history"]) :]  # a new camera: rasterized
    pictures.append(shown_picture(browser))
    np.testing.assert_array_equal(pictures[-1], api_picture(orbited["state"], PRESETS["hatch"]))

    # The light: drag on the gizmo from its centre to its right edge (the light from the right).
    gizmo = browser.find_element(By.ID, "gizmo")
    ActionChains(browser).move_to_element(gizmo).click_and_hold().move_by_offset(20, 0).pause(0.1)\
        .move_by_offset(30, -5).release().perform()  # fmt: skip
    relit = rest_frame(browser)
    during = relit["history"][len(orbited["history"]) :]
    assert "compute only" in during and "raster and compute" not in during  # relighting: compute passes only
    assert relit["state"]["camera"] == orbited["state"]["camera"]
    direction = np.array(relit["state"]["light"]["direction"])
    eye, target = np.array(relit["state"]["camera"]["eye"]), np.array(relit["state"]["camera"]["target"])
    right = np.cross(target - eye, [0.0, 1.0, 0.0])
    assert direction @ (right / np.linalg.norm(right)) > 0.6, direction  # toward the picture's right
    pictures.append(shown_picture(browser))
    np.testing.assert_array_equal(pictures[-1], api_picture(relit["state"], PRESETS["hatch"]))

    # A preset: ink.
    Select(browser.find_element(By.ID, "base")).select_by_value("ink")
    inked = rest_frame(browser)
    assert inked["state"]["style"] == {"base": "ink", "keys": {}}
    pictures.append(shown_picture(browser))
    np.testing.assert_array_equal(pictures[-1], api_picture(inked["state"], PRESETS["ink"]))

    for a, b in zip(pictures, pictures[1:], strict=False):  # every step changed the picture
        assert np.abs(a.astype(int) - b.astype(int)).max(axis=-1).astype(bool).mean() > 0.01

    # The framed view again on a key.
    browser.find_element(By.TAG_NAME, "body").send_keys("f")
    framed = rest_frame(browser)
    assert framed["state"]["camera"] == first["state"]["camera"]

    assert severe_console_messages(browser) == []


def test_a_wrong_token_gets_no_page(server, browser):
    browser.get(server.url.replace(server.viewer.token, "not-the-token"))
    assert "wrong or missing token" in browser.page_source
    assert browser.execute_script("return window.vkhatchView === undefined")
    browser.get(f"{server.base}/")
    assert "wrong or missing token" in browser.page_source
