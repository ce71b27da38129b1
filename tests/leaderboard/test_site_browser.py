"""The published site in a real browser (headless Chromium through Selenium): every table's rows in
headline order, sorting by a column, every link and image resolving, no console errors, a record's
markup shown as text; a screenshot of each page is saved in pytest's temporary folder.

Needs Debian's ``chromium`` and ``chromium-driver`` (``make setup`` installs them) and selenium.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from leaderboard.page import write_report
from tests.conftest import ROOT
from tests.leaderboard.factory import make_record

webdriver = pytest.importorskip("selenium.webdriver")
CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
pytestmark = pytest.mark.skipif(not (CHROMIUM and DRIVER),
                                reason="needs chromium and chromium-driver (make setup installs them)")
SITE = ROOT / "leaderboard" / "index.html"


@pytest.fixture(scope="module")
def browser():
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1000", "--allow-file-access-from-files"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options, service=Service(DRIVER))
    driver.set_page_load_timeout(30)
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def shots(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("screenshots")


def _open(browser, page: Path, shots: Path | None = None) -> None:
    """Load ``page`` afresh (its console log empty); with ``shots``, save a screenshot of it whole."""
    browser.get_log("browser")
    browser.get(page.as_uri())
    if shots is not None:
        height = browser.execute_script("return document.body.scrollHeight")
        browser.set_window_size(1400, min(max(height, 800), 12000))
        browser.save_screenshot(str(shots / f"{page.parent.name}-{page.stem}.png"))
        browser.set_window_size(1400, 1000)


def _errors(browser) -> list[str]:
    return [e["message"] for e in browser.get_log("browser") if e["level"] == "SEVERE"]


def _column(table, col: int) -> list[str]:
    """The sort keys of column ``col`` in row order (one script call, not one per cell)."""
    return table.parent.execute_script(
        "return Array.from(arguments[0].tBodies[0].rows, "
        "r => r.cells[arguments[1]].getAttribute('data-sort'))",
        table, col)


def _ordered(values: list[str], ascending: bool) -> bool:
    present = [float(v) for v in values if v != ""]
    if values[len(present):] != [""] * (len(values) - len(present)):
        return False  # a row without a value sorts last
    return present == sorted(present, reverse=not ascending)


def test_the_site_opens_without_errors_and_every_table_is_in_headline_order(browser, shots):
    _open(browser, SITE, shots)
    assert _errors(browser) == []
    tables = browser.find_elements("css selector", "table.board")
    assert len(tables) >= 6  # a main table per published benchmark, and their extras
    for table in tables:
        col, sort, better = browser.execute_script(
            "var h = arguments[0].querySelector('thead th[aria-sort]');"
            "return [arguments[0].dataset.sortCol, h.getAttribute('aria-sort'), h.dataset.better]", table)
        assert (sort == "ascending") == (better == "lower")
        assert _ordered(_column(table, int(col)), sort == "ascending")


def _names(table) -> list[str]:
    return _column(table, 0)


def test_clicking_a_heading_sorts_by_its_column_both_ways(browser):
    _open(browser, SITE)
    for table in browser.find_elements("css selector", "table.board")[:3]:
        before = _names(table)
        metric = table.find_element("css selector", "thead button[data-col='3']")  # the second metric
        metric.click()
        assert _ordered(_column(table, 3), ascending=True)
        metric.click()
        assert _ordered(_column(table, 3), ascending=False)
        name = table.find_element("css selector", "thead button[data-col='0']")
        name.click()
        ascending = _names(table)
        name.click()
        assert sorted(ascending) == sorted(before) and _names(table) == ascending[::-1]
    assert _errors(browser) == []


def test_every_link_and_image_resolves(browser):
    _open(browser, SITE)
    targets, ids = browser.execute_script(
        "return [Array.from(document.querySelectorAll('a[href]'), a => a.href)"
        ".concat(Array.from(document.images, i => i.src)), "
        "Array.from(document.querySelectorAll('[id]'), e => e.id)]")
    linked = {unquote(urlparse(t).path) for t in targets}
    records = sorted((ROOT / "leaderboard" / "results").glob("*.json"))
    assert records and all(str(r) in linked for r in records)  # every published record has its link
    for url in targets:
        parsed = urlparse(url)
        assert parsed.scheme == "file", url  # offline: nothing from the network
        assert Path(unquote(parsed.path)).is_file(), url
        assert not parsed.fragment or unquote(parsed.fragment) in ids, url
    broken = browser.execute_script(
        "return Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)")
    assert broken == []


def test_markup_in_a_record_renders_as_text(browser, shots, tmp_path):
    evil = "<img src=x onerror=\"document.title='owned'\"><script>window.owned = 1</script>"
    records = [make_record("cnp", label=evil, seed=s) for s in range(2)]
    records += [make_record(seed=s) for s in range(2)]
    (tmp_path / "site").mkdir()
    write_report(records, tmp_path / "site")
    _open(browser, tmp_path / "site" / "index.html", shots)
    assert browser.title == "mvsuite leaderboard"
    assert browser.execute_script("return window.owned === undefined")
    names = [_column(table, 0) for table in browser.find_elements("css selector", "table.board")]
    assert evil in names[0]
    shown = browser.execute_script("return document.querySelector('table.board tbody th').textContent")
    assert {shown} <= {evil, "context-mean (floor)"}
    assert _errors(browser) == []
