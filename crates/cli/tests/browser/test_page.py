"""The page of `siloflow serve` in a real browser (Debian's chromium, headless, by its
chromedriver): it loads the default scene, redraws the flow rate to the command line's number when
the orifice's diameter is edited, shows a bad value's message at its field, and downloads a TOML
that the command line reads back and the command line's figure. Run by tools/test-all after the Rust tests, which built the
binary; SILOFLOW_SCREENSHOT=PATH saves the page as it stands after the edit (docs/serve-page.png
is one)."""
import json
import os
import pathlib
import shutil
import subprocess
import time

import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.common.exceptions import StaleElementReferenceException
from selenium.webdriver.support.ui import WebDriverWait

ROOT = pathlib.Path(__file__).resolve().parents[4]
BINARY = ROOT / "target" / "debug" / "siloflow"


@pytest.fixture
def server():
    process = subprocess.Popen([str(BINARY), "serve", "--port", "0"], stdout=subprocess.PIPE,
                               text=True)
    line = process.stdout.readline()
    url = line.split("serving ")[1].split(" ")[0]
    yield url
    process.kill()
    process.wait()


@pytest.fixture
def browser(tmp_path):
    if not (shutil.which("chromium") and shutil.which("chromedriver")):
        # .ci/run installs them and sets SILOFLOW_REQUIRE_BROWSER, so that CI cannot skip.
        if os.environ.get("SILOFLOW_REQUIRE_BROWSER"):
            pytest.fail("chromium and chromedriver are required (SILOFLOW_REQUIRE_BROWSER)")
        pytest.skip("no chromium and chromedriver: apt-get install chromium chromium-driver")
    options = webdriver.ChromeOptions()
    for flag in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                 "--window-size=1400,900"):
        options.add_argument(flag)
    options.binary_location = shutil.which("chromium")
    options.add_experimental_option("prefs", {"download.default_directory": str(tmp_path)})
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    yield driver
    driver.quit()


def wait(browser, poll=0.1):
    """A wait of at most 20 s that reads again an element the page has just redrawn."""
    return WebDriverWait(browser, 20, poll_frequency=poll,
                         ignored_exceptions=(StaleElementReferenceException,))


def cli(*args):
    return subprocess.run([str(BINARY), *args], check=True, capture_output=True,
                          text=True).stdout


def field(browser, name):
    return wait(browser).until(
        lambda b: b.find_element(By.CSS_SELECTOR, f'input[data-field="{name}"]'))


def shown_rate(browser):
    text = browser.find_element(By.ID, "initial-flow-rate").text
    return float(text.split()[0])


def test_the_page_redraws_to_the_command_lines_number(server, browser, tmp_path):
    browser.get(server)
    diameter = field(browser, "orifice.diameter")
    wait(browser).until(lambda b: b.find_elements(By.ID, "initial-flow-rate"))
    default = json.loads(cli("run", "--format", "json"))["initial_flow_rate"]
    assert shown_rate(browser) == pytest.approx(default, rel=1e-4)
    curve_before = browser.find_element(By.CSS_SELECTOR, "#rate path.curve").get_attribute("d")

    # A wider orifice: the rate shown becomes the command line's for the edited scene.
    started = time.monotonic()
    diameter.clear()
    diameter.send_keys("0.009")
    scene = tmp_path / "edited.toml"

    def redrawn(b):
        scene.write_text(b.find_element(By.ID, "scene").get_property("value"))
        done = subprocess.run([str(BINARY), "run", str(scene), "--format", "json"],
                              capture_output=True, text=True)
        if done.returncode != 0:  # a value half typed ("0.")
            return False
        expected = json.loads(done.stdout)["initial_flow_rate"]
        return expected != default and shown_rate(b) == pytest.approx(expected, rel=1e-4)

    wait(browser, 0.05).until(redrawn)
    # The page's own clock, from the last keystroke to the figure drawn (a 250 ms debounce in it).
    print(f"edit to redrawn figure: {browser.find_element(By.TAG_NAME, 'body').get_attribute('data-redraw-ms')} ms "
          f"(page); {time.monotonic() - started:.3f} s from the first keystroke (test)")
    curve_after = browser.find_element(By.CSS_SELECTOR, "#rate path.curve").get_attribute("d")
    assert curve_after != curve_before
    if os.environ.get("SILOFLOW_SCREENSHOT"):
        browser.save_screenshot(os.environ["SILOFLOW_SCREENSHOT"])

    # The TOML downloaded is the scene shown, and the command line reads it back.
    browser.find_element(By.ID, "download-toml").click()
    downloaded = tmp_path / "scene.toml"
    wait(browser).until(lambda b: downloaded.exists())
    back = json.loads(cli("run", str(downloaded), "--format", "json"))["initial_flow_rate"]
    assert back == pytest.approx(shown_rate(browser), rel=1e-4)

    # The figure downloaded is the command line's, byte for byte.
    browser.find_element(By.ID, "download-svg").click()
    figure = tmp_path / "flow-vs-mass.svg"
    wait(browser).until(lambda b: figure.exists() and figure.stat().st_size > 0)
    cli("plot", str(downloaded), "--figure", "flow-vs-mass", "--label", "A",
        "--out", str(tmp_path / "cli.svg"))
    assert figure.read_bytes() == (tmp_path / "cli.svg").read_bytes()


def test_a_bad_value_is_shown_at_its_field(server, browser):
    browser.get(server)
    diameter = field(browser, "orifice.diameter")
    allowed = diameter.get_attribute("title")
    assert allowed.startswith("allowed: ")
    diameter.clear()
    diameter.send_keys("-1")
    note = wait(browser).until(
        lambda b: b.find_element(By.CSS_SELECTOR, ".field-error"))
    assert "orifice.diameter" in note.text
    assert allowed.removeprefix("allowed: ") in note.text
    assert note.find_element(By.XPATH, "..").find_element(By.TAG_NAME, "input") \
        .get_attribute("data-field") == "orifice.diameter"


def heads(browser):
    """The summary's column heads."""
    rows = browser.find_element(By.ID, "summary").find_elements(By.TAG_NAME, "tr")
    return [c.text for c in rows[0].find_elements(By.TAG_NAME, "td")] if rows else []


def test_a_second_scene_is_compared_with_the_first(server, browser):
    browser.get(server)
    field(browser, "orifice.diameter")
    wait(browser).until(lambda b: b.find_elements(By.ID, "initial-flow-rate"))
    default = shown_rate(browser)
    browser.find_element(By.CSS_SELECTOR, '.tab[data-slot="1"]').click()
    # The form is rebuilt for scene B once its solve is back (its column in the summary).
    wait(browser).until(lambda b: len(heads(b)) == 3)
    diameter = field(browser, "orifice.diameter")
    diameter.clear()
    diameter.send_keys("0.009")
    # Two curves in each figure, and the summary's columns A and B, B's rate the edited one.
    wait(browser).until(
        lambda b: len(b.find_elements(By.CSS_SELECTOR, "#rate path.curve")) == 2
        and shown_rate(b) > 1.5 * default)
    assert heads(browser) == ["", "A", "B"]
    browser.find_element(By.CSS_SELECTOR, '.tab[data-slot="0"]').click()
    wait(browser).until(lambda b: shown_rate(b) == pytest.approx(default, rel=1e-9))


def test_a_run_uploaded_is_validated(server, browser):
    browser.get(server)
    wait(browser).until(lambda b: b.find_elements(By.ID, "initial-flow-rate"))
    scene = (ROOT / "examples/scenes/dem_16mm_orifice_zone.toml").read_text()
    browser.execute_script("document.getElementById('scene').value = arguments[0];", scene)
    run = ROOT / "tests/data/dem/liggghts_mu0.5_Do6mm.txt"
    browser.find_element(By.ID, "run").send_keys(str(run))
    row = wait(browser).until(lambda b: b.find_element(By.ID, "validated-plateau"))
    expected = json.loads(cli("validate", str(ROOT / "examples/scenes/dem_16mm_orifice_zone.toml"),
                              "--dem", str(run), "--format", "json"))[0]["plateau_flow_rate"]
    cells = [c.text for c in row.find_elements(By.TAG_NAME, "td")]
    assert float(cells[1]) == pytest.approx(expected["data"], rel=1e-4)
    assert float(cells[2]) == pytest.approx(expected["model"], rel=1e-4)


def test_a_law_chosen_in_the_form_is_written_to_the_scene(server, browser, tmp_path):
    from selenium.webdriver.support.select import Select
    browser.get(server)
    wait(browser).until(lambda b: b.find_elements(By.ID, "initial-flow-rate"))
    law = wait(browser).until(
        lambda b: b.find_element(By.CSS_SELECTOR, 'select[data-field="pressure.type"]'))
    assert law.get_attribute("value") == "walters"
    Select(law).select_by_value("walker")
    # The TOML says walker, and the rate shown is the command line's for it.
    scene = browser.find_element(By.ID, "scene")
    assert 'type = "walker"' in scene.get_property("value")
    path = tmp_path / "walker.toml"

    def redrawn(b):
        path.write_text(b.find_element(By.ID, "scene").get_property("value"))
        expected = json.loads(cli("run", str(path), "--format", "json"))["initial_flow_rate"]
        return shown_rate(b) == pytest.approx(expected, rel=1e-4)

    wait(browser).until(redrawn)
    default = json.loads(cli("run", "--format", "json"))["initial_flow_rate"]
    assert shown_rate(browser) != pytest.approx(default, rel=1e-4)


def test_the_stresses_and_the_budget_are_drawn(server, browser):
    browser.get(server)
    wait(browser).until(lambda b: b.find_elements(By.CSS_SELECTOR, "#pressures svg"))
    wait(browser).until(lambda b: b.find_elements(By.CSS_SELECTOR, "#budget svg"))
    assert "stresses" in browser.find_element(By.CSS_SELECTOR, "#pressures svg text").text
