"""The viewer's restoration options (chains, max_slope, ligature, min_turn, min_spread).

Against a real server on 127.0.0.1 whose input is a file on disk, so that the command line
the server prints can be run as it is and its result compared with the view's.
"""

import base64
import dataclasses
import json
import shlex
import threading
import urllib.error
import urllib.request
from urllib.parse import parse_qsl

import numpy as np
import pytest
from click.testing import CliRunner

import medial_denoise as md
from medial_denoise.io import InputShape

YY, XX = np.mgrid[:140, :300]
#: Every new option changes the statuses of this shape at 1 % with chains='all' and the
#: other new options off (measured); pinned so that the library's defaults do not matter.
BASE = {"threshold": 0.01, "chains": "all", "max_slope": None, "ligature": None,
        "min_turn": 0.0, "min_spread": 0.0}  # fmt: skip


def _query(kwargs):
    """The query of a view: `BASE` updated with `kwargs` (None is ``none``)."""
    merged = {**BASE, **kwargs}
    merged["threshold"] = f"{merged['threshold'] * 100:g}%25"
    return "&".join(f"{k}={'none' if v is None else v}" for k, v in merged.items())


def tadpole():
    """A disc joined to a bar with a spike and a shallow cap on its side (side chains)."""
    m = (XX - 60) ** 2 + (YY - 70) ** 2 <= 45**2
    m |= (XX >= 60) & (XX < 260) & (YY >= 55) & (YY < 85)
    m |= ((XX - 180) ** 2 + (YY - 55) ** 2 <= 35**2) & (YY >= 85)
    m |= (YY >= 85) & (YY < 93) & (abs(XX - 120) < 8 - (YY - 85))
    return m


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    path = tmp_path_factory.mktemp("view") / "tadpole.npy"
    np.save(path, tadpole())
    return path


@pytest.fixture(scope="module")
def server(source):
    from medial_denoise.viewer import make_server

    shape = InputShape("tadpole", tadpole(), "mask", source=str(source))
    srv = make_server([shape], host="127.0.0.1", port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()
    thread.join(timeout=5)


def _get(server, path):
    """Return (status, content type, body bytes) of a GET, errors included."""
    url = f"http://127.0.0.1:{server.server_address[1]}{path}"
    try:
        with urllib.request.urlopen(url, timeout=60) as resp:
            return resp.status, resp.headers["Content-Type"], resp.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.headers["Content-Type"], exc.read()


def _status(server, query):
    code, _, body = _get(server, f"/api/result?input=0&compact=1{'&' if query else ''}{query}")
    assert code == 200, body[:300]
    doc = json.loads(body)
    return np.frombuffer(base64.b64decode(doc["status"]), dtype=np.uint8), doc


@pytest.mark.parametrize(
    ("query", "kwargs"),
    [
        ("chains=departure", {"chains": "departure"}),
        ("max_slope=0.9", {"max_slope": 0.9}),
        ("ligature=0.9", {"ligature": 0.9}),
        ("min_turn=30", {"min_turn": 30.0}),
        ("min_spread=60", {"min_spread": 60.0}),
        ("min_spread=60&spread_at=head", {"min_spread": 60.0, "spread_at": "head"}),
        ("max_slope=0.9&chains=departure&min_turn=10", {"max_slope": 0.9, "chains": "departure",
                                                        "min_turn": 10.0}),
    ],
)  # fmt: skip
def test_each_new_option_reaches_the_library_and_changes_the_view(server, query, kwargs):
    got, doc = _status(server, _query(kwargs))
    expected = md.denoise(tadpole(), **{**BASE, **kwargs})
    np.testing.assert_array_equal(got, expected.status)
    assert doc["counts"]["restored"] == int((expected.status == md.RESTORED).sum())
    for name, text in parse_qsl(query):  # the command names it unless it is the default
        named = f" --{name.replace('_', '-')} {text}" in doc["command"]
        assert named is (kwargs[name] != getattr(md.DenoiseOptions, name))
    base, _ = _status(server, _query({}))  # the option changes something on this shape
    assert (got != base).any()


@pytest.mark.parametrize("name", ["max_slope", "ligature"])
@pytest.mark.parametrize("text", ["none", "None", "NONE"])
def test_none_turns_the_slope_tests_off(server, name, text):
    got, _ = _status(server, _query({}).replace(f"{name}=none", f"{name}={text}"))
    expected = md.denoise(tadpole(), **{**BASE, name: None})
    np.testing.assert_array_equal(got, expected.status)


@pytest.mark.parametrize(
    ("query", "words"),
    [
        ("chains=sides", "ends, all, departure"),
        ("max_slope=0", "max_slope='0' is neither a number in (0, 10] nor none"),
        ("max_slope=-0.5", "max_slope"),
        ("max_slope=11", "max_slope"),
        ("max_slope=nan", "max_slope"),
        ("max_slope=inf", "max_slope"),
        ("max_slope=", "max_slope"),
        ("max_slope=off", "max_slope"),
        ("ligature=0", "ligature"),
        ("ligature=1e400", "ligature"),
        ("ligature=abc", "ligature"),
        ("min_turn=-1", "min_turn='-1' is not a number in [0, 360]"),
        ("min_turn=361", "min_turn"),
        ("min_turn=none", "min_turn"),
        ("min_turn=nan", "min_turn"),
        ("min_spread=-0.1", "min_spread"),
        ("min_spread=1e9", "min_spread"),
        ("min_spread=x", "min_spread"),
        ("max_slope=0.9&max_slope=1", "more than once"),
    ],
)
def test_bad_new_options_are_one_line_400_json(server, query, words):
    for route in ("result?", "download?format=svg&"):
        code, ctype, body = _get(server, f"/api/{route}input=0&{query}")
        assert code == 400 and ctype.startswith("application/json")
        message = json.loads(body)["error"]
        assert words in message and "\n" not in message and "Traceback" not in message


def _from_text(text):
    return None if text == "none" else float(text)


def test_the_defaults_served_are_denoise_options_defaults(server):
    from medial_denoise.options import CHAINS, FOLLOWS, RESTORATIONS, SPREAD_AT

    code, _, body = _get(server, "/api/options")
    assert code == 200
    doc = json.loads(body)
    opts = md.DenoiseOptions()
    d = doc["defaults"]
    assert d["threshold"] == f"{opts.threshold * 100:g}%" and d["restore"] is opts.restore
    for name in ("restoration", "chains", "follow", "spread_at"):
        assert d[name] == getattr(md.DenoiseOptions, name)
    for name in ("tolerance", "min_gain", "ligature", "max_slope", "min_turn", "min_spread"):
        assert _from_text(d[name]) == getattr(opts, name), name
    assert doc["choices"] == {
        "restoration": list(RESTORATIONS),
        "chains": list(CHAINS),
        "follow": list(FOLLOWS),
        "spread_at": list(SPREAD_AT),
    }
    # the defaults given explicitly are the same view as none given, and as denoise()'s
    explicit = "&".join(f"{k}={'1' if v is True else v}" for k, v in d.items())
    explicit = explicit.replace("%", "%25")
    got, doc_explicit = _status(server, explicit)
    bare, doc_bare = _status(server, "")
    np.testing.assert_array_equal(got, md.denoise(tadpole()).status)
    np.testing.assert_array_equal(bare, got)
    assert doc_bare["command"] == doc_explicit["command"]
    assert shlex.split(doc_bare["command"])[3:] == []  # nothing differs from the defaults


def test_view_and_command_follow_the_library_defaults(monkeypatch):
    """With other library defaults (as the lead may set), the viewer follows them."""
    from medial_denoise.viewer import command, params

    @dataclasses.dataclass(frozen=True)
    class Other(md.DenoiseOptions):
        chains: str = "departure"
        max_slope: float | None = 0.9
        min_turn: float = 5.0

    monkeypatch.setattr(params, "DenoiseOptions", Other)
    monkeypatch.setattr(command, "DenoiseOptions", Other)
    d = params.defaults_document()["defaults"]
    assert (d["chains"], d["max_slope"], d["min_turn"]) == ("departure", "0.9", "5")
    _, view, _ = params.parse_result_query("input=0", 1)
    assert (view.chains, view.max_slope, view.min_turn) == ("departure", 0.9, 5.0)
    assert command.command_line(view, "a.png") == "medial-denoise denoise a.png"
    _, view, _ = params.parse_result_query("input=0&max_slope=none&chains=ends&min_turn=0", 1)
    assert command.command_line(view, "a.png") == (
        "medial-denoise denoise a.png --chains ends --max-slope none --min-turn 0"
    )


@pytest.mark.parametrize(
    "query",
    [
        "",
        "threshold=1%25&chains=departure&max_slope=0.9",
        "threshold=0.123456789%25&chains=all&ligature=0.95&min_turn=12.5&min_spread=33",
        "threshold=40&restoration=paper&tolerance=0.3&max_slope=none&follow=heavy&min_gain=1",
        "restoration=paper&chains=all&max_slope=0.3&min_spread=20&tolerance=0.5&ligature=0.9",
        "threshold=auto&restore=0&max_slope=0.7",
    ],
)
def test_the_command_line_reproduces_the_view_exactly(server, source, tmp_path, query):
    from medial_denoise.cli.main import main

    code, _, body = _get(server, f"/api/result?input=0{'&' if query else ''}{query}")
    assert code == 200, body[:300]
    doc = json.loads(body)
    args = shlex.split(doc["command"])
    assert args[:3] == ["medial-denoise", "denoise", str(source)]
    run = CliRunner().invoke(main, [*args[1:], "-o", str(tmp_path), "-f", "axis", "-q"])
    assert run.exit_code == 0, run.output
    written = json.loads((tmp_path / "tadpole.axis.json").read_text())
    assert written["options"] == doc["options"]
    assert [n["status"] for n in written["nodes"]] == [n["status"] for n in doc["nodes"]]


@pytest.mark.parametrize("fmt", ["mask", "axis", "svg", "branches"])
def test_downloads_with_the_new_options_are_the_files_the_cli_writes(
    server, source, tmp_path, fmt
):
    from medial_denoise.io import write_outputs

    kwargs = {"chains": "departure", "max_slope": 0.9, "ligature": 0.95, "min_turn": 5.0,
              "min_spread": 10.0}  # fmt: skip
    code, _, body = _get(server, f"/api/download?input=0&format={fmt}&{_query(kwargs)}")
    assert code == 200, body[:300]
    kwargs = {**BASE, **kwargs}
    shape = InputShape("tadpole", tadpole(), "mask", source=str(source))
    (path,) = write_outputs(md.denoise(shape.data, **kwargs), shape, tmp_path, formats=[fmt])
    assert body == path.read_bytes()


def test_the_options_paper_pins_are_served_from_the_library(server):
    from medial_denoise.options import PAPER_RULE

    code, _, body = _get(server, "/api/options")
    assert code == 200
    pinned = json.loads(body)["pinned"]
    assert set(pinned) == {"paper"}
    assert set(pinned["paper"]) == set(PAPER_RULE) - {"restoration"}
    assert {"tolerance", "chains", "max_slope", "min_spread"} <= set(pinned["paper"])
    assert not {"threshold", "restore", "follow", "min_gain", "ligature"} & set(pinned["paper"])
    # what is served as pinned is what the library pins: other values give the same view
    free = "chains=all&tolerance=0.5&max_slope=0.3&min_spread=20"
    base, _ = _status(server, "restoration=paper")
    moved, _ = _status(server, f"restoration=paper&{free}")
    np.testing.assert_array_equal(base, moved)
    unpinned, _ = _status(server, f"restoration=segment&{free}")
    assert not np.array_equal(unpinned, _status(server, "restoration=segment")[0])


#: A value other than the default for each option the paper's rule pins, and its flag text.
OFF_DEFAULT = {"tolerance": (0.45, "0.45"), "chains": ("all", "all"),
               "max_slope": (0.35, "0.35"), "min_spread": (25.0, "25")}  # fmt: skip


@pytest.mark.parametrize("name", sorted(OFF_DEFAULT))
@pytest.mark.parametrize("restoration", ["paper", "segment", "average"])
def test_the_command_leaves_out_what_the_paper_rule_pins(name, restoration):
    from medial_denoise.options import PAPER_RULE
    from medial_denoise.viewer.command import command_line
    from medial_denoise.viewer.session import ViewOptions

    assert name in PAPER_RULE
    value, text = OFF_DEFAULT[name]
    assert value != getattr(md.DenoiseOptions, name)
    view = ViewOptions(restoration=restoration, follow="heavy", **{name: value})
    args = shlex.split(command_line(view, "in.png"))
    flag = "--" + name.replace("_", "-")
    # Options the rule does not pin are kept; pinned ones only when the rule is not paper.
    assert args[args.index("--follow") + 1] == "heavy"
    if restoration == "paper":
        assert flag not in args
    else:
        assert args[args.index(flag) + 1] == text
    named = args[args.index("--restoration") + 1] if "--restoration" in args else None
    assert named == (None if restoration == md.DenoiseOptions.restoration else restoration)


def test_under_paper_the_pinned_values_change_neither_the_view_nor_the_command(server):
    free = "chains=all&max_slope=0.35&min_spread=25&tolerance=0.45"
    plain, plain_doc = _status(server, "restoration=paper&follow=heavy")
    moved, moved_doc = _status(server, f"restoration=paper&follow=heavy&{free}")
    np.testing.assert_array_equal(plain, moved)
    assert moved_doc["command"] == plain_doc["command"]
    assert shlex.split(moved_doc["command"])[3:] == ["--restoration", "paper", "--follow", "heavy"]


@pytest.mark.parametrize("missing", [None, "geopandas", "pyogrio"])
def test_download_formats_offer_gpkg_only_with_the_geo_extra(monkeypatch, missing):
    import importlib.util

    from medial_denoise.io import FORMATS
    from medial_denoise.viewer.params import defaults_document

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == missing else real(name, *a)
    )
    formats = defaults_document()["formats"]
    if missing is None:
        pytest.importorskip("geopandas")
        pytest.importorskip("pyogrio")
        assert formats == list(FORMATS)
    else:
        assert formats == [f for f in FORMATS if f != "gpkg"]
