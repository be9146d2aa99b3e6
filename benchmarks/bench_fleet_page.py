"""How long the fleet page takes to load a fleet: the JSON API, and the page in headless Chromium.

    python benchmarks/bench_fleet_page.py [--robots 20] [--days 30] [--every-hours 1]
                                          [--repeats 5] [--screenshot docs/_static/fleet_page.png]

Writes a health store of ``--robots`` robots × 6 joints × ``--days`` days, a verdict per joint
every ``--every-hours`` operating hours (a third of the robots with one joint's spall growing
through the last two thirds of it, the rest healthy: the rows a monitor writes, drawn rather
than simulated, since the page's cost is the store's size), serves it (`gluondiag serve`'s app)
and times ``/api/fleet`` and the page loading in the system's Chromium (Playwright) until every
robot's row shows, best and median of ``--repeats``. ``--screenshot`` saves the page with one
failing joint's trend open.
"""

from __future__ import annotations

import argparse
import math
import shutil
import statistics
import tempfile
import threading
import time
from pathlib import Path

import numpy as np


def write_store(path: Path, robots: int, days: float, every_hours: float, seed: int = 0) -> int:
    from gluondiag.health import HealthStore, Verdict

    rng = np.random.default_rng(seed)
    hours = np.arange(every_hours, 24.0 * days + 1e-9, every_hours)
    rows = 0
    with HealthStore(path) as store:
        for k in range(robots):
            failing = k % 3 == 0
            joint, start = int(rng.integers(1, 7)), hours[-1] / 3
            rate = math.log(0.7 / 0.25) / (hours[-1] - start) * rng.uniform(0.8, 1.2)
            batch = []
            for h in hours:
                for j in range(1, 7):
                    width = 0.25 * math.exp(rate * (h - start)) if failing and j == joint \
                        and h >= start else math.nan
                    error = 0.03 * rng.standard_normal()
                    found = not math.isnan(width) or rng.random() < 0.005
                    estimate = (width if not math.isnan(width) else 0.3) + error
                    batch.append(Verdict(
                        f"robot-{k + 1:02d}", j, float(h), "IF" if found else "Norm",
                        p_faulty=0.99 if found else 0.01,
                        width_mm=estimate if found else math.nan,
                        width_low_mm=estimate - 0.06 if found else math.nan,
                        width_high_mm=estimate + 0.06 if found else math.nan,
                        false_alarm_rate=0.01))
            store.add(batch)
            rows += len(batch)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=20)
    parser.add_argument("--days", type=float, default=30.0)
    parser.add_argument("--every-hours", type=float, default=1.0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--screenshot", type=Path)
    args = parser.parse_args()

    from playwright.sync_api import sync_playwright
    from werkzeug.serving import make_server

    from gluondiag.health import create_app

    path = Path(tempfile.mkdtemp()) / "fleet.db"
    start = time.perf_counter()
    rows = write_store(path, args.robots, args.days, args.every_hours)
    print(f"store: {rows} verdicts of {args.robots} robots x 6 joints x {args.days:g} days "
          f"written in {time.perf_counter() - start:.1f} s ({path.stat().st_size / 1e6:.1f} MB)")
    app = create_app(path)
    server = make_server("127.0.0.1", 0, app, threaded=True)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{server.server_port}/"
    client = app.test_client()
    api = []
    for _ in range(args.repeats):
        tick = time.perf_counter()
        client.get("/api/fleet")
        api.append(time.perf_counter() - tick)
    browser_path = shutil.which("chromium-headless-shell") or shutil.which("chromium")
    pages = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=browser_path)
        page = browser.new_page(viewport={"width": 1100, "height": 900})
        for _ in range(args.repeats):
            tick = time.perf_counter()
            page.goto(url + "?refresh=3600")
            page.wait_for_function(f"document.querySelectorAll('#fleet tbody tr').length "
                                   f"== {args.robots}")
            pages.append(time.perf_counter() - tick)
        if args.screenshot:
            page.click("td.joint.act, td.joint.plan, td.joint.watch")
            page.wait_for_selector("#detail-title")
            page.screenshot(path=str(args.screenshot), full_page=True)
        browser.close()
    server.shutdown()
    print(f"/api/fleet: best {min(api):.2f} s, median {statistics.median(api):.2f} s; the page "
          f"with all {args.robots} robots: best {min(pages):.2f} s, median "
          f"{statistics.median(pages):.2f} s (of {args.repeats})")


if __name__ == "__main__":
    main()
