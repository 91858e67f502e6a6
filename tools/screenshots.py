"""The README's viewer screenshots, taken in a real browser on Rerun's web viewer: a run, a compare and a sweep.

    python tools/screenshots.py [OUT_DIR]      # default docs/

Flies a shipped scenario (`fwjsb run`), three laws on it (`fwjsb compare`) and a small sweep streamed to Rerun's
gRPC server (`fwjsb sweep --connect`, the server saving what it receives), serves each recording with `rerun
--serve-web` and photographs the page in headless Chromium (Debian's chromium; WebGL through SwiftShader) driven by
Playwright. Needs `apt-get install chromium` and `pip install playwright` (development tools: not fwjsb's
dependencies). Look at the pictures before committing them.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "fwjsb" / "scenarios"
FWJSB = [sys.executable, "-m", "fwjsb.cli"]
CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"]
SETTLE_S = 25.0  # the wasm viewer loads, decodes the recording and lays out its views


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening(port: int, wait_s: float = 20.0) -> None:
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.2)
    raise RuntimeError(f"nothing listens on {port}")


def _fly(work: Path) -> dict[str, Path]:
    env = {**os.environ, "RUST_LOG": "off"}
    subprocess.run([*FWJSB, "run", str(SCENARIOS / "paper-circle.yaml"), "--set", "duration_s=60", "--out",
                    str(work / "run")], check=True, env=env)
    subprocess.run([*FWJSB, "compare", str(SCENARIOS / "figure-eight.yaml"), "--set", "duration_s=90", "--out",
                    str(work / "compare")], check=True, env=env, stdout=subprocess.DEVNULL)
    port = _port()
    server = subprocess.Popen([sys.executable, "-m", "rerun", "--save", str(work / "sweep.rrd"), "--port", str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    try:
        _listening(port)
        subprocess.run([*FWJSB, "sweep", str(SCENARIOS / "circle-r40-wind-3mps.yaml"), "--set", "duration_s=60",
                        "--vary", "environment.wind_ned_mps.1=0:6:4", "--laws", "flores,l1_tecs,npfg_tecs",
                        "--runs", "2", "--out",
                        str(work / "sweep"), "--connect", str(port)], check=True, env=env, stdout=subprocess.DEVNULL)
        time.sleep(1.0)
    finally:
        os.killpg(server.pid, signal.SIGINT)
        server.wait(timeout=20)
    return {"viewer-run": work / "run" / "flight.rrd", "viewer-compare": work / "compare" / "comparison.rrd",
            "viewer-sweep": work / "sweep.rrd"}


def _photograph(rrd: Path, png: Path, browser) -> None:
    web, grpc = _port(), _port()
    viewer = subprocess.Popen([sys.executable, "-m", "rerun", "--serve-web", "--bind", "127.0.0.1",
                               "--web-viewer-port", str(web), "--port", str(grpc), str(rrd)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        _listening(web)
        _listening(grpc)
        from urllib.parse import quote

        url = f"http://127.0.0.1:{web}?url={quote(f'rerun+http://127.0.0.1:{grpc}/proxy', safe='')}"
        page = browser.new_page(viewport={"width": 1800, "height": 1000})
        page.goto(url)
        time.sleep(SETTLE_S)
        page.screenshot(path=str(png))
        page.close()
        print(f"wrote {png}")
    finally:
        os.killpg(viewer.pid, signal.SIGTERM)
        viewer.wait(timeout=20)


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs"
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as d:
        recordings = _fly(Path(d))
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
            for name, rrd in recordings.items():
                _photograph(rrd, out / f"{name}.png", browser)
            browser.close()


if __name__ == "__main__":
    main()
