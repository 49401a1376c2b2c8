"""Every control of the viewer's page, driven in a real browser (Playwright, Debian's chromium).

The controls are the page's own: those of ``page.html``, read when the tests are collected,
so that a control added to the page gets a case here, which fails until `VALID` gives it
values. For each control, a valid value must be sent in one request, answered and drawn, and
named on the page's command line, and that command line run through the CLI in-process must
give the statuses the page draws. Each text box is typed bad values (empty, negative, nan,
text, out of range): the error must be shown in words, the drawing left as it was, and a good
value must then bring the view back. Each download format the page offers, under options set
to non-defaults through the page, must be the file its command line writes. No page may log
a console error or throw, except the browser's own log line for each 400 answer to a bad
value typed on purpose.

Skipped unless the ``playwright`` package (extra ``view-test``) and ``/usr/bin/chromium`` are
both there; browsers are never downloaded. The page runs under its own Content-Security-Policy
(no ``bypass_csp``), as a user's browser runs it.
"""

import json
import re
import shlex
import threading
from html.parser import HTMLParser
from importlib import resources
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import numpy as np
import pytest
from click.testing import CliRunner

from _browser import sync_api  # noqa: F401 (skips this module without playwright or chromium)
from medial_denoise.samples import load_sample
from medial_denoise.viewer.params import defaults_document
from test_viewer_options import tadpole


class _PageControls(HTMLParser):
    """The form controls of a page, ``{id: kind}`` in page order, and its download formats."""

    def __init__(self):
        super().__init__()
        self.controls, self.formats, self._select = {}, [], None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in ("input", "select", "textarea", "button"):
            kind = attrs.get("type", "text") if tag == "input" else tag
            self.controls[attrs["id"]] = "button" if tag == "button" else kind
        if tag == "select":
            self._select = attrs["id"]
        if tag == "option" and self._select == "format":
            self.formats.append(attrs["value"])

    def handle_endtag(self, tag):
        if tag == "select":
            self._select = None


_parsed = _PageControls()
_parsed.feed(resources.files("medial_denoise.viewer").joinpath("page.html").read_text())
#: The page's controls, ``{id: kind}`` (``text``, ``checkbox``, ``range``, ``select``,
#: ``textarea``, ``button``), as ``page.html`` lists them.
CONTROLS = _parsed.controls
DEFAULTS = defaults_document()
#: The download formats the page offers, as ``page.html`` lists them, less those this
#: server cannot write (``gpkg`` without the geo extra: page.js removes it).
PAGE_FORMATS = tuple(f for f in _parsed.formats if f in DEFAULTS["formats"])

#: Valid values each control is set to, one case each, from the defaults (``on``/``off`` for
#: a checkbox, the slider's position for the range). Every choice of a select but its default
#: is here (``test_the_page_has_the_controls_this_file_drives`` checks).
VALID = {
    "input": ["1"],
    "slider": ["0", "800"],
    "threshold": ["2%", "30", "auto"],
    "restore": ["off"],
    "tolerance": ["0.4"],
    "restoration": ["segment", "paper"],
    "chains": ["ends", "all"],
    "follow": ["heavy"],
    "min_gain": ["2"],
    "max_slope": ["0.7", "none"],
    "ligature": ["0.9"],
    "min_turn": ["20"],
    "min_spread": ["70"],
    "spread_at": ["head"],
    "limb_length": ["0.5", "none"],
    "limb_ratio": ["0", "2"],
}
#: The controls that set no option, each driven by a test of its own below.
OUTPUTS = {"cli": "every test reads it", "copy": "test_copy", "format": "test_download"}
#: Bad texts for a text box: empty, negative, not a number, text, out of range.
BAD_NUMBER = ("", "-1", "nan", "abc", "1e9", "inf")
BAD = {
    "threshold": ("", "-1", "-1%", "nan", "abc", "100%"),
    # numbers in (0, 10] or none: 0 is out of range too
    **{id_: (*BAD_NUMBER, "0") for id_ in ("max_slope", "ligature", "limb_length")},
}
TEXT_BOXES = [id_ for id_, kind in CONTROLS.items() if kind == "text"]
#: The browser's log line for an HTTP error answer (a page cannot silence it).
HTTP_400_LINE = "Failed to load resource: the server responded with a status of 400 (Bad Request)"


def _valid_cases():
    for id_ in CONTROLS:
        if id_ in OUTPUTS:
            continue
        for value in VALID.get(id_, [None]):  # None: a control this file does not drive
            yield pytest.param(id_, value, id=f"{id_}={value}")


@pytest.fixture(scope="module")
def sources(tmp_path_factory):
    """Two inputs as files, so that the page's command lines can be run as they are."""
    folder = tmp_path_factory.mktemp("controls")
    paths = []
    for name, mask in (("leaf", load_sample("leaf")), ("tadpole", tadpole())):
        paths.append(folder / f"{name}.npy")
        np.save(paths[-1], mask)
    return paths


@pytest.fixture(scope="module")
def url(sources):
    from medial_denoise.io import read_inputs
    from medial_denoise.viewer import make_server

    srv = make_server([shape for path in sources for shape in read_inputs(str(path))])
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{srv.server_address[1]}/"
    srv.shutdown()
    srv.server_close()
    thread.join(timeout=5)


class _Watch:
    """What a page logs: console errors, uncaught exceptions, failed requests, result queries.

    `provoked` holds the URLs of requests a test made bad on purpose: the browser's log line
    for their 400 answer is the one console error allowed.
    """

    def __init__(self, page):
        self.errors, self.results, self.provoked = [], [], set()
        page.on("console", self._console)
        page.on("pageerror", lambda exc: self.errors.append((f"uncaught {exc}", "")))
        page.on(
            "requestfailed", lambda req: self.errors.append((f"failed {req.failure}", req.url))
        )
        page.on("request", lambda req: "/api/result?" in req.url and self.results.append(req.url))

    def _console(self, msg):
        if msg.type == "error":
            self.errors.append((msg.text, msg.location.get("url", "")))

    def unexpected(self):
        """The errors logged so far but for the 400 lines of the provoked requests."""
        return [e for e in self.errors if not (e[0] == HTTP_400_LINE and e[1] in self.provoked)]

    def clear(self):
        """Forget what was logged so far."""
        self.errors.clear()
        self.results.clear()
        self.provoked.clear()


def _load(page, url):
    page.goto(url)
    page.wait_for_function(
        "() => (d => Number(d.drawn) >= 1 && d.answered === d.requested)"
        "(document.getElementById('view').dataset)"
    )


def _open(browser, url):
    context = browser.new_context(
        viewport={"width": 1000, "height": 640}, permissions=["clipboard-read", "clipboard-write"]
    )
    page = context.new_page()
    watch = _Watch(page)
    _load(page, url)
    return page, watch


def _as_loaded(page):
    """Whether every control shows what the page starts with, and the view is its answer."""
    return page.evaluate(
        """(defaults) => {
             const $ = (id) => document.getElementById(id), d = $('view').dataset;
             return $('input').value === '0' && $('error').textContent === ''
               && d.answered === d.requested
               && Object.entries(defaults).every(([id, v]) =>
                    (typeof v === 'boolean' ? $(id).checked : $(id).value) === v); }""",
        DEFAULTS["defaults"],
    )


@pytest.fixture(scope="module")
def shared(browser, url):
    """The module's page; a test that changes a control puts it back (else it is reloaded)."""
    page, watch = _open(browser, url)
    yield page, watch
    page.context.close()


@pytest.fixture
def opened(shared, url):
    page, watch = shared
    if not _as_loaded(page):
        _load(page, url)
    assert watch.unexpected() == []  # loading the page logged nothing either
    watch.clear()
    yield page, watch
    assert watch.unexpected() == []


def _dataset(page):
    return page.evaluate(
        "() => { const d = document.getElementById('view').dataset;"
        " return [Number(d.requested), Number(d.answered), Number(d.drawn)]; }"
    )


def _pixels(page):
    return page.evaluate("() => document.getElementById('view').toDataURL()")


def _statuses(page):
    """The statuses the page draws, by name (its own ``STATUS`` names)."""
    return page.evaluate("() => Array.from(state.status, (s) => STATUS[s])")


def _counts(page):
    keys = ("kept", "restored", "pruned", "specks", "holes")
    return {k: page.text_content(f"#count-{k}") for k in keys}


def _set(page, id_, value):
    """Set control `id_` to `value` as a user would, and wait for the page's answer.

    A text box is filled and left with Tab (one ``change``); the slider is moved (one
    ``input``).
    """
    requested, _, _ = _dataset(page)
    sel, kind = f"#{id_}", CONTROLS[id_]
    if kind == "select":
        page.select_option(sel, value)
    elif kind == "checkbox":
        page.set_checked(sel, value == "on")
    elif kind == "range":
        page.eval_on_selector(
            sel, "(el, v) => { el.value = v; el.dispatchEvent(new Event('input')); }", value
        )
    else:
        page.fill(sel, value)
        page.press(sel, "Tab")
    try:
        page.wait_for_function(
            "(n) => Number(document.getElementById('view').dataset.requested) > n",
            arg=requested,
            timeout=5_000,
        )
    except sync_api.TimeoutError:
        pytest.fail(f"setting #{id_} to {value!r} sent no request")
    page.wait_for_function(
        "() => (d => d.answered === d.requested)(document.getElementById('view').dataset)"
    )


def _sent(watch, start):
    return [
        (url, parse_qs(urlsplit(url).query, keep_blank_values=True))
        for url in watch.results[start:]
    ]


def _js_number(value):
    """A number as JavaScript's ``String()`` writes it (for the values used here)."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def _expected(id_, value, sources):
    """The query member a control's value is sent as, and the words of the command line."""
    if id_ == "input":
        return "input", value, [str(sources[int(value)])]
    if id_ == "slider":  # the page's log scale, 0.01 % to 10 %, to 3 significant digits
        percent = _js_number(float(f"{10 ** (-2 + 3 * int(value) / 1000):.3g}")) + "%"
        return "threshold", percent, ["-t", percent]
    if id_ == "threshold":
        return "threshold", value, ["-t", value]
    if id_ == "restore":
        return "restore", "1" if value == "on" else "0", ["--no-restore"]
    return id_, value, ["--" + id_.replace("_", "-"), value]


def _contains(args, words):
    return any(args[i : i + len(words)] == words for i in range(len(args)))


def _run_command(args, folder, formats="axis"):
    """Run the page's command line through the CLI in-process, writing `formats` to `folder`."""
    from medial_denoise.cli.main import main

    assert args[:2] == ["medial-denoise", "denoise"], args
    run = CliRunner().invoke(main, [*args[1:], "-o", str(folder), "-f", formats, "-q"])
    assert run.exit_code == 0, run.output
    return Path(args[2]).stem


def _command_statuses(args, folder):
    stem = _run_command(args, folder)
    return [
        node["status"] for node in json.loads((folder / f"{stem}.axis.json").read_text())["nodes"]
    ]


def test_the_page_has_the_controls_this_file_drives(opened):
    page, _ = opened
    live = page.evaluate(
        "() => [...document.querySelectorAll('input, select, textarea, button')].map((e) => e.id)"
    )
    assert live == list(CONTROLS)  # page.js made none of its own
    options = DEFAULTS["defaults"]
    assert set(options) <= set(CONTROLS), "options of the viewer with no control on the page"
    undriven = set(CONTROLS) - set(VALID) - set(OUTPUTS)
    assert not undriven, f"controls no test here drives: {sorted(undriven)}"
    for id_, choices in DEFAULTS["choices"].items():
        missing = set(choices) - {options[id_]} - set(VALID[id_])
        assert not missing, f"#{id_}: choices never set by test_a_valid_value: {sorted(missing)}"
        shown = page.eval_on_selector(f"#{id_}", "(el) => [...el.options].map((o) => o.value)")
        assert shown == choices, id_
    for id_, text in options.items():
        if CONTROLS[id_] == "checkbox":
            assert page.is_checked(f"#{id_}") is text, id_
        else:
            assert page.input_value(f"#{id_}") == text, id_
    # the download formats: those the server can write (gpkg only with the geo extra)
    shown = page.eval_on_selector("#format", "(el) => [...el.options].map((o) => o.value)")
    assert shown == [f for f in PAGE_FORMATS if f in DEFAULTS["formats"]]
    assert set(DEFAULTS["formats"]) <= set(PAGE_FORMATS), "formats the page cannot offer"


@pytest.mark.parametrize(("control", "value"), list(_valid_cases()))
def test_a_valid_value(opened, sources, tmp_path, control, value):
    """Sent once, answered, drawn, named on the command line, which computes the same view."""
    page, watch = opened
    assert value is not None, f"#{control} is a control of the page no test drives: add to VALID"
    start = len(watch.results)
    drawn = _dataset(page)[2]
    _set(page, control, value)
    assert page.text_content("#error") == ""
    assert _dataset(page)[2] > drawn  # redrawn
    member, text, words = _expected(control, value, sources)
    sent = _sent(watch, start)
    compact = [query for _, query in sent if query.get("compact") == ["1"]]
    assert len(compact) == 1, [url for url, _ in sent]
    for url, query in sent:  # the full document too, when the axis changed
        assert query[member] == [text], url
    args = shlex.split(page.input_value("#cli"))
    assert _contains(args, words), (words, args)
    statuses = _statuses(page)
    assert statuses == _command_statuses(args, tmp_path)
    counts = _counts(page)
    assert [counts[k] for k in ("pruned", "kept", "restored")] == [
        str(statuses.count(s)) for s in ("pruned", "kept", "restored")
    ]
    _put_back(page, control)


def _put_back(page, id_):
    """Set control `id_` back to what the page starts with (the slider: through the threshold)."""
    if id_ in ("input", "restore"):
        _set(page, id_, "0" if id_ == "input" else "on")
    else:
        id_ = "threshold" if id_ == "slider" else id_
        _set(page, id_, DEFAULTS["defaults"][id_])


@pytest.mark.parametrize("control", TEXT_BOXES)
def test_a_bad_value_is_shown_in_words_and_the_view_stays(opened, control):
    page, watch = opened
    good = page.input_value(f"#{control}")
    command, pixels, counts = page.input_value("#cli"), _pixels(page), _counts(page)
    statuses, drawn = _statuses(page), _dataset(page)[2]
    link = page.get_attribute("#download", "href")
    bad_values = BAD.get(control, BAD_NUMBER)
    for bad in bad_values:
        start = len(watch.results)
        _set(page, control, bad)
        sent = _sent(watch, start)
        assert len(sent) == 1 and sent[0][1][control] == [bad], sent
        watch.provoked.add(sent[0][0])
        error = page.text_content("#error")
        assert f"'{bad}'" in error and control in error, (bad, error)
        assert len(re.findall("[a-z]{2,}", error)) >= 4, error  # words, not a code
        assert "\n" not in error and "Traceback" not in error and "File " not in error
        assert page.input_value("#cli") == ""  # no command for a view not computed,
        assert page.get_attribute("#download", "href") is None  # nor a download,
        page.select_option("#format", "svg")  # whichever format is picked
        assert page.get_attribute("#download", "href") is None
        page.select_option("#format", "mask")
        assert _dataset(page)[2] == drawn and _pixels(page) == pixels, bad  # not redrawn
        assert _counts(page) == counts and _statuses(page) == statuses
    _set(page, control, good)
    assert page.text_content("#error") == ""
    assert _dataset(page)[2] > drawn
    assert page.input_value("#cli") == command and _statuses(page) == statuses
    assert page.get_attribute("#download", "href") == link
    assert _pixels(page) == pixels
    # the browser logged one 400 line per bad value, and nothing else
    assert sorted(watch.errors) == sorted((HTTP_400_LINE, url) for url in watch.provoked)


#: Options set to other values than the defaults through the page's controls, for the
#: downloads (not 'paper', which would pin some of them).
NON_DEFAULT = (
    ("threshold", "1.5%"),
    ("tolerance", "0.3"),
    ("chains", "all"),
    ("follow", "heavy"),
    ("min_gain", "1"),
    ("max_slope", "0.8"),
    ("ligature", "0.95"),
    ("min_turn", "10"),
    ("min_spread", "40"),
    ("spread_at", "head"),
    ("limb_length", "2"),
    ("limb_ratio", "0.3"),
)


@pytest.fixture(scope="module")
def downloads(browser, url, tmp_path_factory):
    """One page with `NON_DEFAULT` set, and the files its command line writes in every format."""
    page, watch = _open(browser, url)
    for id_, value in NON_DEFAULT:
        _set(page, id_, value)
    assert page.text_content("#error") == ""
    args = shlex.split(page.input_value("#cli"))
    for id_, value in NON_DEFAULT:
        assert _contains(args, _expected(id_, value, None)[2]), (id_, args)
    folder = tmp_path_factory.mktemp("written")
    stem = _run_command(args, folder, ",".join(PAGE_FORMATS))
    yield page, watch, folder, stem
    assert watch.unexpected() == []
    page.context.close()


@pytest.mark.parametrize("fmt", PAGE_FORMATS)
def test_download_is_the_file_the_command_line_writes(downloads, fmt):
    from medial_denoise.io import SUFFIXES

    page, watch, folder, stem = downloads
    page.select_option("#format", fmt)
    # the link carries the view drawn: the query of the last request, and the format
    link = parse_qs(urlsplit(page.get_attribute("#download", "href")).query)
    last = parse_qs(urlsplit(watch.results[-1]).query)
    assert link.pop("format") == [fmt] and link == {
        k: v for k, v in last.items() if k != "compact"
    }
    with page.expect_download() as info:
        page.click("#download")
    download = info.value
    written = folder / f"{stem}{SUFFIXES[fmt]}"
    assert download.suggested_filename == written.name
    assert Path(download.path()).read_bytes() == written.read_bytes()
    assert watch.unexpected() == []


def test_copy_puts_the_command_line_on_the_clipboard(opened):
    page, _ = opened
    _set(page, "threshold", "2%")
    command = page.input_value("#cli")
    assert command.endswith(" -t 2%")
    page.click("#copy")
    assert page.evaluate("() => navigator.clipboard.readText()") == command


def test_wheel_zooms_and_drag_pans_without_a_request(opened):
    page, watch = opened
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    start, view = len(watch.results), page.evaluate("() => ({ ...state.view })")
    drawn = _dataset(page)[2]
    page.mouse.move(x, y)
    page.mouse.wheel(0, -200)  # zoom in about the pointer
    page.wait_for_function(
        "(n) => Number(document.getElementById('view').dataset.drawn) > n", arg=drawn
    )
    zoomed = page.evaluate("() => ({ ...state.view })")
    assert zoomed["s"] > view["s"]
    # the point under the pointer stays put
    canvas_x = x - box["x"]
    assert (canvas_x - zoomed["tx"]) / zoomed["s"] == pytest.approx(
        (canvas_x - view["tx"]) / view["s"]
    )
    page.mouse.down()
    page.mouse.move(x + 40, y + 25, steps=4)
    page.mouse.up()
    panned = page.evaluate("() => ({ ...state.view })")
    assert (panned["tx"] - zoomed["tx"], panned["ty"] - zoomed["ty"]) == pytest.approx((40, 25))
    assert panned["s"] == zoomed["s"] and len(watch.results) == start  # drawn on the page only
