"""The viewer's page in a real browser: Playwright driving Debian's chromium.

Skipped unless the ``playwright`` package (extra ``view-test``) and ``/usr/bin/chromium`` are
both there; browsers are never downloaded (no ``playwright install``).
"""

import os
import threading

import numpy as np
import pytest

import medial_denoise as md
from _browser import sync_api  # noqa: F401 (skips this module without playwright or chromium)
from medial_denoise.io import InputShape
from test_viewer_options import tadpole


def _shapes():
    box = np.zeros((80, 120), dtype=bool)
    box[15:65, 15:105] = True
    box[38:42, 105:112] = True  # a spur
    box[5:7, 5:7] = True  # a speck
    ell = np.zeros((60, 60), dtype=bool)
    ell[5:55, 5:22] = True
    ell[38:55, 5:55] = True
    return [
        InputShape("box", box, "mask", source="box.png"),
        InputShape("ell", ell, "mask"),
        InputShape("tadpole", tadpole(), "mask", source="tadpole.png"),
    ]


def _edge_classes(result):
    """Numbers of axis edges drawn pruned, kept and restored (the page's rule)."""
    edges = result.edges(kept_only=False)
    st = result.status[edges]
    pruned = (st == md.PRUNED).any(axis=1)
    restored = ~pruned & (st == md.RESTORED).any(axis=1)
    return int(pruned.sum()), int((~pruned & ~restored).sum()), int(restored.sum())


@pytest.fixture(scope="module")
def url():
    from medial_denoise.viewer import make_server

    srv = make_server(_shapes())
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{srv.server_address[1]}/"
    srv.shutdown()
    srv.server_close()


@pytest.fixture
def page(browser, url):
    # the page's CSP forbids eval, which Playwright's string predicates use
    page = browser.new_page(viewport={"width": 1000, "height": 640}, bypass_csp=True)
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("requestfailed", lambda req: errors.append(req.url))
    page.goto(url)
    page.wait_for_function("document.getElementById('view').dataset.drawn >= '1'")
    yield page
    assert errors == []
    page.close()


def _drawn(page):
    return page.evaluate(
        """() => { const d = document.getElementById('view').dataset;
                   return [Number(d.prunedEdges), Number(d.keptEdges), Number(d.restoredEdges),
                           Number(d.drawn)]; }"""
    )


def _counts(page):
    keys = ("kept", "restored", "pruned", "specks", "holes")
    return {k: int(page.text_content(f"#count-{k}")) for k in keys}


def _wait_redraw(page, before):
    """Wait for a redraw after `before`, and for the answer to the latest request.

    A text field that was filled also fires ``change`` when it loses focus (to the next
    control changed), so one change can send two requests; the earlier answer may be drawn
    first, and is not the view the test asked for.
    """
    page.wait_for_function(f"Number(document.getElementById('view').dataset.drawn) > {before}")
    page.wait_for_function(
        "(d => d.answered !== undefined && d.answered === d.requested)"
        "(document.getElementById('view').dataset)"
    )


def _set_threshold(page, value):
    before = _drawn(page)[3]
    page.fill("#threshold", value)
    page.dispatch_event("#threshold", "change")
    _wait_redraw(page, before)


@pytest.mark.parametrize(
    ("text", "kwargs"), [("0", {"threshold_area": 0.0}), ("2%", {"threshold": 0.02})]
)
def test_drawn_axis_and_counts_match_the_library(page, text, kwargs):
    _set_threshold(page, text)
    expected = md.denoise(_shapes()[0].data, **kwargs)
    assert tuple(_drawn(page)[:3]) == _edge_classes(expected)
    per = np.bincount(expected.status, minlength=3)
    assert _counts(page) == {
        "kept": per[1],
        "restored": per[2],
        "pruned": per[0],
        "specks": expected.removed.specks,
        "holes": int(expected.removed.holes.sum()),
    }


def test_dragging_the_slider_prunes_more(page):
    kept = []
    for value in ("0", "500", "1000"):  # 0.01 %, ~0.3 %, 10 %
        before = _drawn(page)[3]
        page.eval_on_selector(
            "#slider",
            "(el, v) => { el.value = v; el.dispatchEvent(new Event('input')); }",
            value,
        )
        _wait_redraw(page, before)
        page.wait_for_load_state("networkidle")
        kept.append(_drawn(page)[1] + _drawn(page)[2])
    assert page.input_value("#threshold") == "10%"
    expected = md.denoise(_shapes()[0].data, threshold=0.1)
    assert tuple(_drawn(page)[:3]) == _edge_classes(expected)
    assert kept[0] > kept[-1]


def test_restore_off_draws_no_red(page):
    _set_threshold(page, "2%")
    before = _drawn(page)[3]
    page.uncheck("#restore")
    _wait_redraw(page, before)
    assert _drawn(page)[2] == 0 and _counts(page)["restored"] == 0
    assert "--no-restore" in page.input_value("#cli")


def test_bad_threshold_shows_the_error(page):
    page.fill("#threshold", "-3")
    page.dispatch_event("#threshold", "change")
    page.wait_for_function("document.getElementById('error').textContent.length > 0")
    assert "negative" in page.text_content("#error")


def test_input_switching_and_hover(page):
    before = _drawn(page)[3]
    page.select_option("#input", "1")
    _wait_redraw(page, before)
    expected = md.denoise(_shapes()[1].data)
    assert tuple(_drawn(page)[:3]) == _edge_classes(expected)
    root = int(expected.axis.roots[0])
    box = page.locator("#view").bounding_box()
    pos = page.evaluate(
        """(i) => { const g = state.geom, v = state.view;
                    return [v.s * g.x[i] + v.tx, v.s * g.flip * g.y[i] + v.ty]; }""",
        root,
    )
    page.mouse.move(box["x"] + pos[0], box["y"] + pos[1])
    tip = page.locator("#tip")
    tip.wait_for(state="visible")
    assert int(tip.get_attribute("data-node")) == root
    assert f"radius {float(f'{expected.radii[root]:.4g}'):g}" in tip.text_content()


def test_cli_command_shows_only_what_differs_from_the_defaults(page):
    assert page.input_value("#cli") == "medial-denoise denoise box.png"
    _set_threshold(page, "1.5%")
    before = _drawn(page)[3]
    page.select_option("#restoration", "paper")
    _wait_redraw(page, before)
    assert page.input_value("#cli") == "medial-denoise denoise box.png -t 1.5% --restoration paper"


def test_every_restoration_control_reaches_the_library_and_the_command(page):
    _set_threshold(page, "1%")
    before = _drawn(page)[3]
    page.select_option("#chains", "all")
    _wait_redraw(page, before)
    before = _drawn(page)[3]
    page.fill("#min_gain", "1")
    page.dispatch_event("#min_gain", "change")
    _wait_redraw(page, before)
    res = md.denoise(_shapes()[0].data, threshold=0.01, chains="all", min_gain=1.0)
    assert _counts(page)["restored"] == int((res.status == md.RESTORED).sum())
    assert page.input_value("#cli").endswith("--chains all --min-gain 1")


def test_slider_input_to_painted_frame_is_recorded(page):
    before = _drawn(page)[3]
    page.evaluate(
        "() => { const s = document.getElementById('slider'); s.value = '600';"
        " s.dispatchEvent(new Event('input')); }"
    )
    _wait_redraw(page, before)
    page.wait_for_function("document.getElementById('view').dataset.frameMs !== undefined")
    assert 0 < float(page.get_attribute("#view", "data-frame-ms")) < 10_000


@pytest.mark.parametrize("fmt", ["svg", "axis", "branches"])
def test_download_link_fetches_the_file_the_cli_writes(page, tmp_path, fmt):
    from medial_denoise.io import write_outputs

    _set_threshold(page, "1.5%")
    page.select_option("#restoration", "paper")
    page.select_option("#format", fmt)
    href = page.get_attribute("#download", "href")
    assert href.startswith("api/download?") and f"format={fmt}" in href
    body = page.evaluate(
        "async (h) => Array.from(new Uint8Array(await (await fetch(h)).arrayBuffer()))", href
    )
    shape = _shapes()[0]
    res = md.denoise(shape.data, threshold=0.015, tolerance=0.1, restoration="paper")
    (path,) = write_outputs(res, shape, tmp_path, formats=[fmt])
    assert bytes(body) == path.read_bytes()


def test_screenshot(page, tmp_path):
    _set_threshold(page, "1%")
    path = os.environ.get("VIEWER_SCREENSHOT") or str(tmp_path / "viewer.png")
    page.screenshot(path=path)
    assert os.path.getsize(path) > 1000


def test_controls_start_at_the_library_defaults(page):
    opts = md.DenoiseOptions()
    assert page.input_value("#threshold") == f"{opts.threshold * 100:g}%"
    assert page.is_checked("#restore") is opts.restore
    for name in ("restoration", "chains", "follow", "spread_at"):
        assert page.input_value(f"#{name}") == getattr(md.DenoiseOptions, name)
    numbers = ("tolerance", "min_gain", "max_slope", "ligature", "min_turn", "min_spread")
    for name in (*numbers, "limb_length"):
        text = page.input_value(f"#{name}")
        assert (None if text == "none" else float(text)) == getattr(opts, name), name
    assert page.input_value("#cli") == "medial-denoise denoise box.png"


def _change(page, selector, value):
    before = _drawn(page)[3]
    if page.evaluate(f"document.querySelector('{selector}').tagName") == "SELECT":
        page.select_option(selector, value)
    else:
        page.fill(selector, value)
        page.dispatch_event(selector, "change")
    _wait_redraw(page, before)


def _restored(kwargs):
    res = md.denoise(tadpole(), threshold=0.01, **kwargs)
    return int((res.status == md.RESTORED).sum())


def test_max_slope_and_chains_change_the_counts_and_the_command(page):
    _change(page, "#input", "2")
    _set_threshold(page, "1%")
    _change(page, "#chains", "all")
    _change(page, "#max_slope", "none")
    _change(page, "#ligature", "none")
    _change(page, "#min_turn", "0")
    _change(page, "#min_spread", "0")
    off = {"chains": "all", "max_slope": None, "ligature": None, "min_turn": 0, "min_spread": 0}
    assert _counts(page)["restored"] == _restored(off)
    _change(page, "#max_slope", "0.9")
    assert _counts(page)["restored"] == _restored({**off, "max_slope": 0.9}) != _restored(off)
    assert (" --max-slope 0.9" in page.input_value("#cli")) is (md.DenoiseOptions.max_slope != 0.9)
    _change(page, "#chains", "departure")
    both = {**off, "max_slope": 0.9, "chains": "departure"}
    assert _counts(page)["restored"] == _restored(both) != _restored({**off, "max_slope": 0.9})
    departure_named = " --chains departure" in page.input_value("#cli")
    assert departure_named is (md.DenoiseOptions.chains != "departure")
    assert tuple(_drawn(page)[:3]) == _edge_classes(md.denoise(tadpole(), threshold=0.01, **both))
    _change(page, "#max_slope", "none")
    # the command names max_slope only when none is not the library's default
    has_flag = "--max-slope none" in page.input_value("#cli")
    assert has_flag is (md.DenoiseOptions.max_slope is not None)
    assert "--max-slope 0.9" not in page.input_value("#cli")


def test_bad_max_slope_shows_the_error_and_clears_the_command(page):
    page.fill("#max_slope", "0")
    page.dispatch_event("#max_slope", "change")
    page.wait_for_function("document.getElementById('error').textContent.length > 0")
    assert "max_slope" in page.text_content("#error")
    assert page.input_value("#cli") == ""


def _control_states(page):
    """``{id: (disabled, title)}`` of every option control of the page."""
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('#side input, #side select')]
                 .map((el) => [el.id, [el.disabled, el.title]]))"""
    )


def test_paper_greys_out_the_options_it_pins_and_only_those(page):
    from medial_denoise.viewer.params import PINNED

    before = _control_states(page)
    assert not any(disabled for disabled, _ in before.values())
    pinned = set(PINNED["paper"]) & set(before)  # 'direction' has no control
    assert pinned == {"tolerance", "chains", "max_slope", "min_spread", "limb_length"}
    n = _drawn(page)[3]
    page.select_option("#restoration", "paper")
    _wait_redraw(page, n)
    paper = _control_states(page)
    for id_, (disabled, title) in paper.items():
        assert disabled is (id_ in pinned), id_
        if id_ in pinned:
            assert title == "pinned by the paper's rule"
            assert "pinned" in page.get_attribute(f"label[for={id_}]", "class")
        else:
            assert title == before[id_][1], id_
    n = _drawn(page)[3]
    page.select_option("#restoration", "segment")
    _wait_redraw(page, n)
    assert _control_states(page) == before  # enabled again, with their own titles
    assert not page.get_attribute("label[for=max_slope]", "class")


def test_under_paper_the_command_and_the_queries_leave_out_the_pinned_options(page):
    from urllib.parse import parse_qs

    from medial_denoise.viewer.params import PINNED

    _set_threshold(page, "1.5%")
    _change(page, "#tolerance", "0.45")
    _change(page, "#chains", "all")
    _change(page, "#min_spread", "25")
    _change(page, "#follow", "heavy")
    free = "-t 1.5% --tolerance 0.45 --chains all --follow heavy --min-spread 25"
    assert page.input_value("#cli") == f"medial-denoise denoise box.png {free}"
    _change(page, "#restoration", "paper")
    # What a user types to get this view: the greyed values are not part of it.
    paper = "medial-denoise denoise box.png -t 1.5% --restoration paper --follow heavy"
    assert page.input_value("#cli") == paper
    sent = parse_qs(page.get_attribute("#download", "href").split("?", 1)[1])
    assert sent["restoration"] == ["paper"] and sent["follow"] == ["heavy"]
    assert not set(PINNED["paper"]) & set(sent)
    res = md.denoise(_shapes()[0].data, threshold=0.015, restoration="paper", follow="heavy")
    assert _counts(page)["restored"] == int((res.status == md.RESTORED).sum())
    assert tuple(_drawn(page)[:3]) == _edge_classes(res)
    # Back to segment: the controls' own values count again, from the first request on.
    _change(page, "#restoration", "segment")
    segment = "--tolerance 0.45 --restoration segment --chains all --follow heavy --min-spread 25"
    assert page.input_value("#cli") == f"medial-denoise denoise box.png -t 1.5% {segment}"
    res = md.denoise(_shapes()[0].data, threshold=0.015, tolerance=0.45, restoration="segment",
                     chains="all", follow="heavy", min_spread=25.0)  # fmt: skip
    assert tuple(_drawn(page)[:3]) == _edge_classes(res)
