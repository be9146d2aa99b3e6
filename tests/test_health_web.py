"""The fleet page (`gluondiag serve`): its JSON API, and the page itself in a real headless
browser (the system's Chromium driven by Playwright)."""

from __future__ import annotations

import math
import shutil
import threading

import pytest

from gluondiag import cli
from gluondiag.health import HealthStore, Verdict, create_app

BROWSER = shutil.which("chromium-headless-shell") or shutil.which("chromium")


def verdicts(robot: str, joint: int, hours, state: str = "IF", width_mm: float = 0.4):
    faulty = state != "Norm"
    return [Verdict(robot, joint, h, state, width_mm=width_mm + 0.002 * h if faulty else math.nan,
                    width_low_mm=width_mm - 0.05 + 0.002 * h if faulty else math.nan,
                    width_high_mm=width_mm + 0.05 + 0.002 * h if faulty else math.nan,
                    false_alarm_rate=0.01) for h in hours]


@pytest.fixture
def store(tmp_path):
    path = tmp_path / "health.db"
    with HealthStore(path) as health:
        health.add(verdicts("cell-1", 3, range(1, 40)) + verdicts("cell-1", 1, range(1, 40),
                                                                  "Norm"))
        health.set_spectra("cell-1", 39.0, {3: ([0.0, 3.58, 7.0], [-10.0, 5.0, -12.0])})
    return path


def test_the_api_gives_each_joints_trend_and_series(store):
    client = create_app(store).test_client()
    fleet = client.get("/api/fleet").get_json()
    assert fleet["error"] is None and [r["name"] for r in fleet["robots"]] == ["cell-1"]
    joints = {j["joint"]: j for j in fleet["robots"][0]["joints"]}
    assert joints[1]["alarm"] == "ok" and joints[3]["alarm"] != "ok" and joints[3]["state"] == "IF"
    series = client.get("/api/joint/cell-1/3").get_json()
    assert len(series["hours"]) == 39 and series["width_mm"][0] == pytest.approx(0.402)
    assert series["spectrum"]["level_db"] == [-10.0, 5.0, -12.0]
    assert series["spectrum"]["lines"]["bpfo"] == pytest.approx(3.585, abs=1e-3)
    assert client.get("/api/joint/cell-1/1").get_json()["spectrum"] is None
    assert client.get("/api/joint/cell-9/3").status_code == 404


def test_the_api_reports_a_bad_store_instead_of_failing(tmp_path):
    corrupt = tmp_path / "corrupt.db"
    corrupt.write_bytes(b"not a database" * 100)
    answer = create_app(corrupt).test_client().get("/api/fleet")
    assert answer.status_code == 200 and "cannot read the health store" in answer.get_json()["error"]


@pytest.fixture
def served(request):
    """A function serving the app of a store on a free local port, stopped after the test."""
    from werkzeug.serving import make_server

    servers = []

    def serve(path):
        server = make_server("127.0.0.1", 0, create_app(path), threaded=True)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        servers.append(server)
        return f"http://127.0.0.1:{server.server_port}/?refresh=0.3"

    yield serve
    for server in servers:
        server.shutdown()


@pytest.fixture
def page():
    if BROWSER is None:
        pytest.skip("no Chromium on this machine (apt install chromium-headless-shell)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=BROWSER)
        yield browser.new_page()
        browser.close()


def test_the_page_shows_the_fleet_and_follows_new_verdicts(store, served, page):
    """The page loads with the robot the store holds, shows a robot that a monitor writes
    while it is open (it asks again every 0.3 s here), and draws a joint's trend on a click."""
    page.goto(served(store))
    page.wait_for_selector("tr[data-robot='cell-1']")
    row = page.locator("tr[data-robot='cell-1'] td.joint")
    assert row.count() == 2 and "IF" in page.inner_text("td[data-joint='3']")
    with HealthStore(store) as health:
        health.add(verdicts("cell-2", 5, range(1, 12), "OFZ"))
    page.wait_for_selector("tr[data-robot='cell-2']", timeout=5000)
    assert "OFZ" in page.inner_text("tr[data-robot='cell-2'] td[data-joint='5']")
    page.click("tr[data-robot='cell-1'] td[data-joint='3']")
    page.wait_for_selector("#detail-title")
    assert page.locator("#detail circle.estimate").count() == 39
    assert page.locator("svg#spectrum path").count() == 1 and "bpfo" in page.text_content(
        "svg#spectrum")
    assert page.inner_text("#error") == ""


def test_the_page_survives_an_empty_or_a_bad_store(tmp_path, served, page):
    empty = tmp_path / "empty.db"
    HealthStore(empty).close()
    page.goto(served(empty))
    page.wait_for_function("document.getElementById('error').textContent.length > 0")
    assert "no verdicts yet" in page.inner_text("#error")
    corrupt = tmp_path / "corrupt.db"
    corrupt.write_bytes(b"not a database" * 100)
    page.goto(served(corrupt))
    page.wait_for_function("document.getElementById('error').textContent.length > 0")
    assert "cannot read the health store" in page.inner_text("#error")


def test_serve_refuses_a_store_it_cannot_read_in_one_line(tmp_path, capsys):
    assert cli.main(["serve", "--store", str(tmp_path / "none.db")]) == 1
    assert capsys.readouterr().err.splitlines() == [
        f"gluondiag serve: error: no store at {tmp_path / 'none.db'}"]
