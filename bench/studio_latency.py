"""How long a parameter change takes to reach the screen in `meshfilter
studio` (issue: <= 100 ms at 10^5 faces, <= 1 s at 10^6), measured in
headless Chromium as the page measures it: from the request leaving the page
to the frame after the redraw, for a 10-step Taubin filter whose step count
is moved. Prints, per mesh, the median and range of RUNS moves and the
median split into server (the command, in memory), transfer (HTTP, both
ways), draw (updating the geometry) and present (rendering until the next
frame; on this machine WebGL runs on SwiftShader, the CPU renderer), and
the server's time for the same runs with no browser running.

    bench/run.sh studio        (or: python bench/studio_latency.py [RUNS])

Needs the release binary (cargo build --release), chromium and chromedriver
(apt-get install chromium chromium-driver) and selenium (pip)."""

import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python" / "tests"))
from studio_browser import chromium, open_page, set_number, studio  # noqa: E402

BINARY = ROOT / "target" / "release" / "meshfilter"


def server_alone(url: str, runs: int) -> float:
    """The same runs posted straight to the API, no browser running: the
    median of the server's own seconds (ms)."""
    import json
    import struct
    import urllib.request

    seconds = []
    for i in range(runs + 1):
        body = json.dumps({"command": "smooth", "params": {"steps": 12 + 2 * (i % 2)}}).encode()
        with urllib.request.urlopen(urllib.request.Request(url + "api/run", data=body, method="POST")) as r:
            data = r.read()
        (n,) = struct.unpack_from("<I", data)
        seconds.append(json.loads(data[4:4 + n])["seconds"])
    return 1000 * statistics.median(seconds[1:])


def measure(mesh: pathlib.Path, runs: int) -> None:
    with tempfile.TemporaryDirectory() as save, studio(BINARY, str(mesh), "--save-dir", save) as url:
        alone = server_alone(url, runs)
    with tempfile.TemporaryDirectory() as save, studio(BINARY, str(mesh), "--save-dir", save) as url, chromium() as driver:
        open_page(driver, url)
        set_number(driver, "steps", 10)
        latencies, parts = [], []
        for i in range(runs):
            latencies.append(set_number(driver, "steps", 12 + 2 * (i % 2)))
            parts.append(driver.execute_script("return window.studio.lastTimings;"))
        faces = driver.execute_script("return document.getElementById('mesh-info').textContent;")
    split = {k: statistics.median(p[k] for p in parts) for k in parts[0]}
    print(f"{faces}: median {statistics.median(latencies):.0f} ms "
          f"(range {min(latencies):.0f}-{max(latencies):.0f}, {runs} moves); "
          + ", ".join(f"{k} {v:.0f}" for k, v in split.items())
          + f"; the server alone, no browser running: {alone:.0f} ms")


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 9
    with tempfile.TemporaryDirectory() as tmp:
        for resolution in (317, 1000):  # 100,172 and 1,000,000 faces
            clean = pathlib.Path(tmp) / f"torus{resolution}.ply"
            noisy = pathlib.Path(tmp) / f"noisy-torus-{resolution}.ply"
            subprocess.run([str(BINARY), "-q", "generate", "torus", "--resolution", str(resolution), "-o", str(clean)], check=True)
            subprocess.run([str(BINARY), "-q", "noise", str(clean), "-o", str(noisy), "--sigma", "0.3"], check=True)
            measure(noisy, runs)


if __name__ == "__main__":
    main()
