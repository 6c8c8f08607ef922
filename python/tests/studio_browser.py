"""Drives `meshfilter studio` in headless Chromium (Selenium): shared by the
browser test (test_studio_browser.py) and the latency bench
(bench/studio_latency.py).

Chromium and its driver come from Debian (`apt-get install chromium
chromium-driver`, which .ci/run does when they are missing); WebGL runs on
SwiftShader, the CPU renderer, so no GPU is needed."""

from __future__ import annotations

import contextlib
import os
import pathlib
import shutil
import subprocess
import time
from typing import Iterator


def browser_available() -> bool:
    return bool(shutil.which("chromium") and shutil.which("chromedriver"))


@contextlib.contextmanager
def studio(binary: pathlib.Path, *args: str) -> Iterator[str]:
    """Starts `meshfilter studio ARGS --no-open`; yields its URL."""
    proc = subprocess.Popen(
        [str(binary), "studio", "--no-open", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        if "http://127.0.0.1:" not in line:
            raise RuntimeError(f"the studio did not start: {line} {proc.stderr.read() if proc.stderr else ''}")
        yield line.split()[2]
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@contextlib.contextmanager
def chromium(width: int = 1280, height: int = 860):
    """A headless Chromium under Selenium, with software WebGL."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    options = Options()
    options.binary_location = shutil.which("chromium") or "chromium"
    for arg in ("--headless=new", "--no-sandbox", "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader", f"--window-size={width},{height}",
                "--disable-dev-shm-usage"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver") or "chromedriver"), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def wait_for(driver, script: str, timeout: float = 60.0, poll: float = 0.02):
    """Waits until the JavaScript expression `script` is truthy; returns it.
    (Each poll is a WebDriver round trip that costs CPU in the browser: the
    latency waits poll slowly, so as not to slow down what they measure.)"""
    end = time.monotonic() + timeout
    while True:
        value = driver.execute_script(f"return {script};")
        if value:
            return value
        if time.monotonic() > end:
            state = driver.execute_script("return JSON.stringify({ready: window.studio && window.studio.ready, runs: window.studio && window.studio.runs, error: window.studio && window.studio.lastError, status: document.getElementById('status').textContent})")
            raise TimeoutError(f"{script} did not become true: {state}")
        time.sleep(poll)


def open_page(driver, url: str) -> None:
    driver.get(url)
    wait_for(driver, "window.studio && window.studio.ready && window.studio.runs >= 1 && !window.studio.busy")


def set_number(driver, flag: str, value: float) -> float:
    """Types `value` into the parameter `flag` as one change, waits for its
    result on screen; returns the latency the page measured (ms, from the
    request leaving the page to the frame after the redraw)."""
    runs = driver.execute_script("return window.studio.runs;")
    driver.execute_script(
        "const el = document.querySelector(`input[type=number][data-flag='${arguments[0]}']`);"
        "el.value = String(arguments[1]); el.dispatchEvent(new Event('input'));", flag, value)
    wait_for(driver, f"window.studio.runs > {runs} && !window.studio.busy && window.studio.lastHeader.command.includes('--{flag}={value:g}')", poll=0.5)
    latency = float(driver.execute_script("return window.studio.lastLatencyMs;"))
    if os.environ.get("STUDIO_TIMINGS"):
        print(flag, value, latency, driver.execute_script("return window.studio.lastTimings;"))
    return latency


def canvas_image(driver) -> str:
    return driver.execute_script("return document.getElementById('view').toDataURL('image/png');")
