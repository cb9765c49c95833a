"""The explorers in a real browser: the Voilà app of ``python -m dem_asphalt explore`` driven by
Playwright on the system's Chromium (never a downloaded browser).

A slider, a dropdown and a typed value are changed as a user would; the test asserts that the
figure's picture changes and that the numbers printed on the page are the ones the Python API
gives for the new values (parsed from the page, computed here in the test's own process).
Screenshots of the page and of each explorer go to tests/output/browser/ (look at them).
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed "
                                "(apt-get install -y chromium); .ci/run installs it")
OUT = Path(__file__).parent / "output" / "browser"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
NUMBER = r"-?[0-9.]+(?:e[+-]?[0-9]+)?"


def _values(text: str) -> list[float]:
    return [float(q) for q in re.findall(NUMBER, text)]


@pytest.fixture(scope="module")
def app_url():
    from dem_asphalt.app import free_port, voila_command

    port = free_port()
    OUT.mkdir(parents=True, exist_ok=True)
    log = open(OUT / "voila.log", "wb")          # noqa: SIM115 (closed below)
    proc = subprocess.Popen(voila_command(port), stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/"
    try:
        for _ in range(120):
            if proc.poll() is not None:
                raise RuntimeError(f"voila exited: {(OUT / 'voila.log').read_text()[-2000:]}")
            try:
                urllib.request.urlopen(url, timeout=2)
                break
            except OSError:
                time.sleep(0.5)
        else:
            raise RuntimeError("voila did not answer in 60 s")
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


@pytest.fixture(scope="module")
def page(app_url, tmp_path_factory):
    from playwright.sync_api import sync_playwright

    OUT.mkdir(parents=True, exist_ok=True)
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(str(profile), executable_path=CHROMIUM, headless=True,
                                                   args=ARGS, viewport={"width": 1250, "height": 900})
        pg = ctx.pages[0]
        pg.goto(app_url, wait_until="domcontentloaded")
        for css in (".contact-output img", ".weibull-output img", ".mix-output img"):
            pg.locator(css).wait_for(timeout=120_000)
        pg.screenshot(path=str(OUT / "app.png"), full_page=True)
        yield pg
        ctx.close()


def _picture(pg, css) -> str:
    return hashlib.sha256(pg.locator(css).screenshot()).hexdigest()


TIMES = {}


def _changed(pg, css, before, what=None):
    """Wait for the text of ``css`` to change; records how long the page took (a number for
    tests/output/browser/response_times.json, not a timed test)."""
    t0 = time.perf_counter()
    pg.wait_for_function("([c, o]) => document.querySelector(c).innerText !== o", arg=[css, before],
                         timeout=60_000)
    if what:
        TIMES[what] = round(time.perf_counter() - t0, 3)
        (OUT / "response_times.json").write_text(json.dumps(TIMES, indent=1))


def _picture_changed(pg, css, before, timeout=60.0) -> bool:
    """Whether the picture of ``css`` differs from the hash ``before`` within ``timeout`` seconds
    (the new PNG lands after the text; on a loaded machine that can take seconds)."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout:
        if _picture(pg, css) != before:
            return True
        pg.wait_for_timeout(250)
    return False


def test_the_contact_explorer_follows_its_rate_slider_and_law_dropdown(page):
    from dem_asphalt.widgets import CONTACT_LAWS, contact_case, contact_numbers

    readout = ".contact-readout"
    before, pic0 = page.locator(readout).inner_text(), _picture(page, ".contact-output")
    page.locator(".contact-rate .noUi-handle").first.click()
    page.keyboard.press("ArrowRight")           # one step of 0.25 decades: 1 -> 10^0.25 mm/s
    _changed(page, readout, before, "contact: rate slider, three laws")
    text = page.locator(readout).inner_text()
    assert _picture_changed(page, ".contact-output", pic0)
    page.locator(".contact-output").screenshot(path=str(OUT / "contact_explorer.png"))
    lines = text.splitlines()
    assert len(lines) == 3
    for name, line in zip(CONTACT_LAWS, lines, strict=True):
        assert line.startswith(name)
        q = contact_numbers(contact_case(name, rate_mm_per_s=10**0.25)[2])
        peak, least, dissipated = _values(line.split(":", 1)[1])
        # the page prints 4 significant digits
        assert peak == pytest.approx(q["peak"], rel=6e-4, abs=1e-12)
        assert least == pytest.approx(q["min"], rel=6e-4, abs=1e-12)
        assert dissipated == pytest.approx(q["dissipated"] * 1e3, rel=6e-4, abs=1e-12)
    # one law alone: one line, one panel
    before = text
    page.locator(".contact-law select").select_option("Burgers")
    _changed(page, readout, before, "contact: law dropdown, Burgers alone")
    one = page.locator(readout).inner_text()
    assert one.startswith("Burgers") and len(one.splitlines()) == 1


def test_the_mix_explorer_follows_its_gradation_dropdown(page):
    import math

    import numpy as np

    from dem_asphalt.mix import Gradation, MixDesign

    readout = ".mix-readout"
    before, pic0 = page.locator(readout).inner_text(), _picture(page, ".mix-output")
    page.locator(".mix-gradation select").select_option("AC11")
    _changed(page, readout, before, "mix: gradation dropdown")
    assert _picture_changed(page, ".mix-output", pic0)
    page.locator(".mix-output").screenshot(path=str(OUT / "mix_explorer.png"))
    stones, t_mm, phi_b, voids = _values(page.locator(readout).inner_text())[:4]
    # the same specimen from the library's parts, by hand: 1.2 kg of mix at 6 % binder, the
    # stones above 2 mm, 65 mm high in the 100 mm mould, seed 1
    mix = MixDesign(Gradation.preset("AC11"), 0.06, cutoff=2e-3)
    stone_volume = 1.2 * (1 - 0.06) * (1 - mix.fines_fraction) / mix.stone.density
    radii, t, vols = mix.sample(stone_volume=stone_volume, rng=1)
    va = 1 - 4 / 3 * math.pi * np.sum((radii + t) ** 3) / (math.pi / 4 * 0.1**2 * 0.065)
    assert stones == radii.size
    assert t_mm == pytest.approx(t * 1e3, rel=6e-4)
    assert phi_b == pytest.approx(vols.binder_volume_fraction, rel=6e-4)
    assert voids == pytest.approx(100 * va, rel=6e-4, abs=1e-3)


def test_the_weibull_explorer_takes_a_typed_force_and_refuses_a_bad_one(page):
    import math

    readout = ".weibull-readout"
    box = page.locator(".weibull-force input")
    before = page.locator(readout).inner_text()
    box.fill("2000")
    box.press("Enter")
    _changed(page, readout, before, "weibull: typed force")
    text = page.locator(readout).inner_text()
    found = re.search(rf"stress F/R0s² = ({NUMBER}) MPa, median strength ({NUMBER}) MPa, failure "
                      rf"probability ({NUMBER})", text)
    assert found, text
    stress, median, p_f = (float(q) for q in found.groups())
    r = 4e-3
    sigma = 2000 / (r / 2) ** 2                  # paper Eq 8 with R0s = r/2
    assert stress == pytest.approx(sigma / 1e6, rel=6e-4)
    assert median == pytest.approx(386.5 * (math.log(2) * 244e-9 / r**3) ** (1 / 3.87), rel=6e-4)
    assert p_f == pytest.approx(1 - math.exp(-((sigma / 386.5e6) ** 3.87) * r**3 / 244e-9), rel=6e-4)
    box.fill("-5")
    box.press("Enter")
    page.locator(".weibull-refused").get_by_text("refused").wait_for(timeout=30_000)
    note = page.locator(".weibull-refused").inner_text()
    assert "F = -5 N is outside the valid range" in note and "kept 2000 N" in note
    page.wait_for_timeout(1000)
    assert page.locator(readout).inner_text() == text        # the shown numbers stay those of 2000 N
    assert float(box.input_value()) == 2000.0
    page.locator(".weibull-output").screenshot(path=str(OUT / "weibull_explorer.png"))
    page.screenshot(path=str(OUT / "app_after.png"), full_page=True)

