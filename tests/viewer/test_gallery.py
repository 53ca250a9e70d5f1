"""``vtb gallery`` in a real browser (headless Chromium over the DevTools protocol): the
cards, a filter hiding the right ones, no console errors, from file:// and over HTTP; and
the folder rules."""

import functools
import http.server
import shutil
import threading
from pathlib import Path

import numpy as np
import pytest

from dataset.quality.inspection import inspect_data
from tests.bad_input.refusal import assert_refused
from tests.viewer.chromium import Browser, chromium_binary
from viewer.gallery.build import build_gallery
from viewer.gallery.manifest import MANIFEST
from vtb.cli import main

needs_chromium = pytest.mark.skipif(
    chromium_binary() is None,
    reason="no chromium binary (apt-get install -y --no-install-recommends chromium)",
)

FILTER = """(() => {
  const e = id => document.getElementById(id);
  e('metric').value = %r; e('op').value = '>'; e('value').value = %r;
  e('value').dispatchEvent(new Event('input'));
  return window.gallery.visible().sort();
})()"""
IMAGES_LOADED = """Promise.all(Array.from(document.images).map(i => i.complete ? 1 :
  new Promise(r => { i.onload = i.onerror = r; }))).then(() =>
  Array.from(document.images).filter(i => i.naturalWidth > 0).length)"""


@pytest.fixture(scope="module")
def gallery(recordings, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("gallery") / "g"
    report = build_gallery([recordings], out)
    assert report.cards == 3 and report.thumbnails == 3
    return out


@pytest.fixture(scope="module")
def served(gallery):
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(gallery))
    handler.log_message = lambda *a: None  # type: ignore[attr-defined]
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/index.html"
    server.shutdown()
    thread.join()


@needs_chromium
def test_the_gallery_in_a_browser(gallery, served, recordings, tmp_path) -> None:
    metrics = {e.metrics.episode_id: e.metrics for e in inspect_data([recordings]).episodes}
    values = sorted(m.peak_force for m in metrics.values())
    threshold = (values[0] + values[1]) / 2  # between the two lowest: hides one card
    expected = sorted(k for k, m in metrics.items() if m.peak_force > threshold)
    with Browser() as browser:
        for url in ((gallery / "index.html").as_uri(), served):
            browser.open(url)
            assert browser.evaluate("document.querySelectorAll('.card').length") == 3
            assert browser.evaluate("document.querySelectorAll('img[loading=lazy]').length") == 3
            assert browser.evaluate(IMAGES_LOADED) == 3
            assert browser.evaluate(FILTER % ("peak_force", f"{threshold:.6f}")) == expected
            assert len(expected) == 2
            assert browser.evaluate("document.getElementById('count').textContent") == (
                "2 of 3 shown"
            )
            hidden = browser.evaluate(
                "Array.from(document.querySelectorAll('.card[hidden]')).map(c => c.dataset.episode)"
            )
            assert hidden == sorted(set(metrics) - set(expected))
            shot = browser.screenshot(tmp_path / "gallery.png")
            assert shot.stat().st_size > 10_000
        assert browser.errors == []


def test_the_gallery_replaces_only_a_gallery(recordings, gallery, tmp_path, capsys) -> None:
    assert (gallery / MANIFEST).exists()
    before = (gallery / "index.html").stat().st_mtime_ns
    assert main(["gallery", str(recordings), "--out", str(gallery), "--quiet"]) == 0
    assert (gallery / "index.html").stat().st_mtime_ns >= before
    assert "3 cards" in capsys.readouterr().out
    other = tmp_path / "notes"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    assert_refused(
        capsys,
        ["gallery", str(recordings), "--out", str(other)],
        "a folder that is not a gallery",
        [other],
        [other / "index.html"],
    )
    empty = tmp_path / "empty"
    empty.mkdir()
    assert_refused(
        capsys,
        ["gallery", str(empty), "--out", str(tmp_path / "g2")],
        "no episode files",
        [empty],
        [tmp_path / "g2", tmp_path / "g2.partial"],
    )


def test_a_gallery_of_an_export_and_one_with_rrd_files(exported, recordings, tmp_path) -> None:
    report = build_gallery([exported], tmp_path / "ds")
    assert (report.cards, report.thumbnails, report.rrd_files) == (2, 2, 0)
    page = (tmp_path / "ds" / "index.html").read_text()
    assert f"vtb view --dataset {exported} --episode 1" in page
    one = tmp_path / "one"
    one.mkdir()
    shutil.copy(recordings / "pump_bottle_000003.mcap", one)
    report = build_gallery([one], tmp_path / "rrd", rrd=True)
    assert report.rrd_files == 1
    assert (tmp_path / "rrd" / "rrd" / "pump_bottle_000003.rrd").stat().st_size > 0
    assert 'href="rrd/pump_bottle_000003.rrd"' in (tmp_path / "rrd" / "index.html").read_text()


@needs_chromium
def test_a_thousand_cards_load_their_thumbnails_lazily(tmp_path) -> None:
    from dataset.quality.inspection import inspect_signals
    from tests.dataset.quality.synthetic import press
    from viewer.gallery.page import ASSETS, Card, page_html
    from viewer.gallery.sparkline import sparkline
    from viewer.gallery.thumbnails import small_jpeg

    signals = [
        press(duration=4.0, contact=(1.0, 3.0), peak=20.0 + i % 50, episode_id=f"ep_{i:04d}")
        for i in range(1000)
    ]
    inspection = inspect_signals(signals)
    (tmp_path / ASSETS).mkdir()
    cards = []
    for i, e in enumerate(inspection.episodes):
        name = f"{ASSETS}/{i}.jpg"
        (tmp_path / name).write_bytes(small_jpeg(np.full((48, 64, 3), i % 255, np.uint8)))
        spark = sparkline(signals[i].push, "z force")
        cards.append(Card(e, name, spark, spark, None, "uv run vtb view X"))
    (tmp_path / "index.html").write_text(page_html("1000 cards", cards, ""))
    with Browser() as browser:
        browser.open((tmp_path / "index.html").as_uri())
        assert browser.evaluate("document.querySelectorAll('.card').length") == 1000
        loaded = browser.evaluate(
            "Array.from(document.images).filter(i => i.complete && i.naturalWidth > 0).length"
        )
        assert 0 < loaded < 200  # only the cards near the viewport fetched theirs
        shown = browser.evaluate(FILTER % ("peak_force", "68.5"))
        assert len(shown) == 20  # peaks 69 N each twentieth episode
        assert browser.errors == []
