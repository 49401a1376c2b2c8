"""The viewer's redraw in a real browser: time from a slider input event to the painted frame.

Run from the repository root (needs ``pip install '.[view-test]'`` and Debian's chromium at
``/usr/bin/chromium``):

    python benchmarks/viewer_redraw.py [--moves 25]

Inputs: the same 'animal' masks as ``viewer_latency.py`` (~10k and ~50k axis nodes). For each,
the page is opened once (the full axis document is fetched), then the slider is moved to
`--moves` positions one after another; for each move the page records, in
``canvas.dataset.frameMs``, the time from the ``input`` event to the frame after the one
drawn with the new statuses (i.e. once it is painted). Then a drag: 60 input events 16 ms
apart (a 60 Hz drag of about one second); printed are how long after the last event the
last frame was painted and whether that frame shows the last position's counts.
"""

from __future__ import annotations

import argparse
import statistics
import threading
import time

from medial_denoise.io import InputShape
from medial_denoise.viewer import make_server
from viewer_latency import animal_mask

CHROMIUM = "/usr/bin/chromium"


def _move(page, value):
    before = int(page.get_attribute("#view", "data-drawn") or 0)
    page.evaluate(
        "(v) => { const s = document.getElementById('slider'); s.value = String(v);"
        " s.dispatchEvent(new Event('input')); }",
        value,
    )
    page.wait_for_function(
        f"Number(document.getElementById('view').dataset.drawn) > {before}", timeout=60_000
    )
    page.wait_for_timeout(50)  # let the next frame record frameMs
    return float(page.get_attribute("#view", "data-frame-ms"))


def measure(page, moves):
    """Slider moves one by one, then a drag; the page shows the input to measure."""
    times = [_move(page, 200 + (600 * i) // max(1, moves - 1)) for i in range(moves)]
    # A drag: events every 16 ms, then wait for the page to settle on the last one.
    t0 = time.perf_counter()
    page.evaluate(
        """async () => { const s = document.getElementById('slider');
           for (let i = 0; i < 60; i++) { s.value = String(300 + 8 * i);
             s.dispatchEvent(new Event('input')); await new Promise(r => setTimeout(r, 16)); } }"""
    )
    sent = time.perf_counter()
    page.wait_for_timeout(100)
    last = page.text_content("#count-kept")
    deadline = time.time() + 30
    while time.time() < deadline:
        page.wait_for_timeout(100)
        now = page.text_content("#count-kept")
        if now == last:
            break
        last = now
    settled = time.perf_counter()
    return times, sent - t0, settled - sent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=25)
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    shapes = [InputShape(f"animal-x{k}", animal_mask(k), "mask") for k in (1, 5)]
    server = make_server(shapes)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1000, "height": 640}, bypass_csp=True)
            for index, shape in enumerate(shapes):
                page.goto(base)
                page.wait_for_function(
                    "document.getElementById('view').dataset.drawn >= '1'", timeout=120_000
                )
                if index:
                    before = int(page.get_attribute("#view", "data-drawn"))
                    page.select_option("#input", str(index))
                    page.wait_for_function(
                        f"Number(document.getElementById('view').dataset.drawn) > {before}",
                        timeout=120_000,
                    )
                times, drag, settle = measure(page, args.moves)
                times.sort()
                print(
                    f"{shape.name}: input event -> painted frame over {len(times)} moves: "
                    f"median {statistics.median(times):.0f} ms, "
                    f"p90 {times[int(0.9 * (len(times) - 1))]:.0f} ms, max {times[-1]:.0f} ms; "
                    f"drag of 60 events in {drag:.2f} s settled {settle:.2f} s after the last"
                )
            browser.close()
    finally:
        server.shutdown()
        server.server_close()


if __name__ == "__main__":
    main()
