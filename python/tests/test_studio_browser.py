"""`meshfilter studio` in a real browser (headless Chromium): the page
loads, a parameter moved redraws the canvas, a picked vertex reaches the
command line, an uploaded mesh replaces the loaded one, and the command
line the page saves reproduces its result through the CLI, byte for byte.
Writes a screenshot (target/studio-screenshot.png) and the latencies it
measured (target/studio-latency.json)."""

import json
import os
import pathlib
import shlex
import statistics
import subprocess

import pytest

from conftest import ROOT, cli_binary
from studio_browser import browser_available, canvas_image, chromium, open_page, set_number, studio, wait_for

# Skipped where there is no browser, except in CI (.ci/run installs one
# and sets MESHFILTER_REQUIRE_BROWSER).
pytestmark = pytest.mark.skipif(
    not browser_available() and not os.environ.get("MESHFILTER_REQUIRE_BROWSER"),
    reason="needs chromium and chromedriver (apt-get install chromium chromium-driver)")


def test_the_page_drives_the_cli(tmp_path: pathlib.Path):
    binary = cli_binary()
    save = tmp_path / "save"
    save.mkdir()
    big = tmp_path / "torus.ply"
    # 317 x 158 vertices, 100,172 triangles: the 10^5-face case.
    subprocess.run([str(binary), "-q", "generate", "torus", "--resolution", "317", "-o", str(big)], check=True)
    noisy = tmp_path / "noisy-torus.ply"
    subprocess.run([str(binary), "-q", "noise", str(big), "-o", str(noisy), "--sigma", "0.3"], check=True)
    with studio(binary, "--save-dir", str(save)) as url, chromium() as driver:
        open_page(driver, url)
        before = canvas_image(driver)
        set_number(driver, "steps", 40)
        after = canvas_image(driver)
        assert before != after, "the canvas did not change"
        # Pick a vertex: the demo surface fills the middle of the view.
        driver.execute_script("document.querySelector('input[name=pick][value=vertices]').click();")
        from selenium.webdriver.common.action_chains import ActionChains
        canvas = driver.find_element("id", "view")
        runs = driver.execute_script("return window.studio.runs;")
        ActionChains(driver).move_to_element(canvas).click().perform()
        wait_for(driver, f"window.studio.runs > {runs} && !window.studio.busy")
        assert driver.execute_script("return window.studio.state.fixedVertices.size;") == 1
        assert "--fix " in driver.execute_script("return window.studio.lastHeader.command;")
        # Save, then run the saved command line on its own.
        driver.execute_script("document.getElementById('save-name').value = 'browser.ply';")
        driver.find_element("id", "save").click()
        saved = wait_for(driver, "window.studio.saved")
        result = save / "browser.ply"
        kept = result.read_bytes()
        result.unlink()
        words = shlex.split(saved["command"])
        assert words[0] == "meshfilter" and "--steps=40" in words and "--fix" in words
        subprocess.run([str(binary), "-q", *words[1:]], check=True)
        assert result.read_bytes() == kept, "the saved command line does not reproduce the page's result"
        # Each colour map redraws the surface.
        shown = canvas_image(driver)
        for colour in ("normal-error", "curvature", "displacement"):
            driver.execute_script(
                "const s = document.getElementById('colour'); s.value = arguments[0];"
                "s.dispatchEvent(new Event('change'));", colour)
            now = canvas_image(driver)
            assert now != shown, colour
            shown = now
        driver.execute_script("document.getElementById('panel').scrollTop = 0;")
        screenshot = ROOT / "target" / "studio-screenshot.png"
        screenshot.parent.mkdir(exist_ok=True)
        driver.save_screenshot(str(screenshot))
        # A 10^5-face mesh through the page's own upload control.
        driver.execute_script("document.querySelector('input[name=pick][value=none]').click();")
        driver.find_element("id", "upload").send_keys(str(noisy))
        wait_for(driver, "window.studio.generation === 1 && window.studio.lastHeader.generation === 1"
                 " && !window.studio.busy", timeout=120)
        assert driver.execute_script("return document.getElementById('mesh-info').textContent;").startswith("noisy-torus.ply")
        assert driver.execute_script("return window.studio.state.fixedVertices.size;") == 0
        latencies = [set_number(driver, "steps", s) for s in (12, 14, 16, 18, 20)]
        assert all(latency > 0 for latency in latencies)
    report = {
        "mesh_faces": 100172,
        "binary": str(binary),
        "latency_ms": latencies,
        "median_ms": statistics.median(latencies),
    }
    (ROOT / "target" / "studio-latency.json").write_text(json.dumps(report, indent=1))
    print(f"studio latency on 10^5 faces ({os.path.basename(str(binary.parent))} build): "
          f"median {report['median_ms']:.0f} ms of {latencies}")
