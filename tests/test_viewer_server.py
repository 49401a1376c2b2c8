"""The viewer's HTTP API, against a real server on 127.0.0.1 (port 0) in a thread."""

import base64
import http.client
import json
import threading
import urllib.error
import urllib.request

import numpy as np
import pytest

import medial_denoise as md
from medial_denoise.io import InputShape


def _shapes():
    box = np.zeros((60, 90), dtype=bool)
    box[10:50, 10:80] = True
    box[28:32, 80:86] = True  # a spur: pruned at 1 %, kept at 0
    box[3:5, 3:5] = True  # a speck
    box[20:22, 30:32] = False  # a pinhole
    lshape = np.zeros((50, 50), dtype=bool)
    lshape[5:45, 5:20] = True
    lshape[30:45, 5:45] = True
    return [InputShape("box", box, "mask", source="box.png"), InputShape("ell", lshape, "mask")]


@pytest.fixture(scope="module")
def server():
    from medial_denoise.viewer import make_server

    srv = make_server(_shapes(), host="127.0.0.1", port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()
    thread.join(timeout=5)


def _url(server, path):
    return f"http://127.0.0.1:{server.server_address[1]}{path}"


def _get(server, path):
    """Return (status, content type, body bytes) of a GET, errors included."""
    try:
        with urllib.request.urlopen(_url(server, path), timeout=30) as resp:
            return resp.status, resp.headers["Content-Type"], resp.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.headers["Content-Type"], exc.read()


def _raw(server, path, method="GET", headers=None):
    """Send a request line as given (no client-side normalisation of the path)."""
    conn = http.client.HTTPConnection("127.0.0.1", server.server_address[1], timeout=30)
    conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
    if headers is None:
        headers = {"Host": f"127.0.0.1:{server.server_address[1]}"}
    for key, value in headers.items():
        conn.putheader(key, value)
    conn.endheaders()
    resp = conn.getresponse()
    body = resp.read()
    conn.close()
    return resp.status, body


def test_inputs_lists_the_shapes(server):
    status, ctype, body = _get(server, "/api/inputs")
    assert status == 200 and ctype.startswith("application/json")
    assert [(d["index"], d["name"]) for d in json.loads(body)] == [(0, "box"), (1, "ell")]


@pytest.mark.parametrize("path", ["/", "/index.html", "/page.js"])
def test_assets_are_served(server, path):
    status, ctype, body = _get(server, path)
    assert status == 200 and len(body) > 500
    assert ("javascript" if path.endswith(".js") else "html") in ctype
    assert b"http://" not in body and b"https://" not in body  # nothing from the internet


@pytest.mark.parametrize(
    ("query", "kwargs"),
    [
        ("input=0&threshold=1%25", {"threshold": 0.01}),
        ("input=0&threshold=0", {"threshold_area": 0.0}),
        ("input=0&threshold=40&restore=0", {"threshold_area": 40.0, "restore": False}),
        ("input=1&threshold=2%25&tolerance=0&restoration=segment",
         {"threshold": 0.02, "tolerance": 0.0, "restoration": "segment"}),
        ("input=1&threshold=auto", {"threshold": "auto"}),
        ("input=0", {}),
    ],
)  # fmt: skip
def test_result_equals_the_library_and_compact_equals_full(server, query, kwargs):
    index = int(query.split("&")[0].split("=")[1])
    expected = md.denoise(_shapes()[index].data, **kwargs)
    status, _, body = _get(server, f"/api/result?{query}")
    assert status == 200
    doc = json.loads(body)
    assert doc["schema"] == "medial-denoise/axis/2"
    names = [node["status"] for node in doc["nodes"]]
    assert names == [md.STATUS_NAMES[s] for s in expected.status]
    assert np.allclose([n["radius"] for n in doc["nodes"]], expected.radii)
    assert doc["removed"] == expected.removed.as_dict()
    status, _, body = _get(server, f"/api/result?{query}&compact=1")
    assert status == 200
    compact = json.loads(body)
    codes = np.frombuffer(base64.b64decode(compact["status"]), dtype=np.uint8)
    assert codes.tolist() == expected.status.tolist()
    assert compact["axis_id"] == doc["axis_id"]
    assert compact["counts"] == doc["counts"]
    per = np.bincount(expected.status, minlength=3)
    assert compact["counts"]["kept"] == per[1] and compact["counts"]["restored"] == per[2]
    assert compact["counts"]["pruned"] == per[0]


def test_speck_removal_changes_the_axis_id(server):
    kept_all = json.loads(_get(server, "/api/result?input=0&threshold=0&compact=1")[2])
    pruned = json.loads(_get(server, "/api/result?input=0&threshold=1%25&compact=1")[2])
    assert kept_all["counts"]["specks"] == 0 and pruned["counts"]["specks"] == 1
    assert pruned["counts"]["holes"] == 1
    assert kept_all["axis_id"] != pruned["axis_id"]
    assert kept_all["n_nodes"] != pruned["n_nodes"]


def test_threshold_is_monotone(server):
    kept = []
    for t in ("0.01%25", "0.1%25", "1%25", "5%25"):
        doc = json.loads(_get(server, f"/api/result?input=1&threshold={t}&restore=0&compact=1")[2])
        kept.append(doc["counts"]["kept"])
    assert kept == sorted(kept, reverse=True) and kept[0] > kept[-1]


@pytest.mark.parametrize(
    ("query", "status", "words"),
    [
        ("", 400, "missing parameter 'input'"),
        ("input=2", 404, "not an input index"),
        ("input=-1", 404, "not an input index"),
        ("input=%EF%BC%91", 404, "not an input index"),  # a full-width digit
        ("input=0&threshold=abc", 400, "not a percentage"),
        ("input=0&threshold=-1", 400, "negative"),
        ("input=0&threshold=100%25", 400, "not less than 100%"),
        ("input=0&threshold=nan", 400, "not a percentage"),
        ("input=0&tolerance=inf", 400, "tolerance"),
        ("input=0&tolerance=11", 400, "tolerance"),
        ("input=0&restore=yes", 400, "restore"),
        ("input=0&restoration=best", 400, "average, segment, paper"),
        ("input=0&input=1", 400, "more than once"),
        ("input=0&foo=1", 400, "unknown parameter"),
        ("input=0&compact=2", 400, "compact"),
        ("input=0&" + "x" * 600, 414, "longer than"),
        ("input=0&&&", 400, "malformed"),
    ],
)
def test_bad_queries_are_clear_4xx_json(server, query, status, words):
    code, ctype, body = _get(server, f"/api/result?{query}")
    assert code == status
    assert ctype.startswith("application/json")
    message = json.loads(body)["error"]
    assert words in message and "Traceback" not in message and "\n" not in message


@pytest.mark.parametrize(
    "path",
    [
        "/../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/..%2f..%2fetc%2fpasswd",
        "/%252e%252e/etc/passwd",
        "//etc/passwd",
        "/etc/passwd",
        "/page.html/../../pyproject.toml",
        "/server.py",
        "/session.py",
        "/api/../server.py",
        "/api/result/../../../etc/passwd",
        "/page.js%00.html",
        "/C:/Windows/win.ini",
        "/api/inputs/..",
        "http://example.com/etc/passwd",
    ],
)
def test_path_traversal_is_not_found(server, path):
    status, body = _raw(server, path)
    assert status == 404
    assert json.loads(body) == {"error": "not found"}


@pytest.mark.parametrize(
    ("method", "path", "headers", "status"),
    [
        ("POST", "/api/inputs", None, 405),
        ("DELETE", "/", None, 405),
        ("GET", "/api/inputs", {"Host": "evil.example:80"}, 403),
        ("GET", "/api/inputs", {}, 403),
        ("BREW", "/", None, 501),
    ],
)
def test_other_methods_and_foreign_hosts_are_refused(server, method, path, headers, status):
    code, body = _raw(server, path, method, headers)
    assert code == status
    text = body.decode()
    assert "error" in json.loads(text) and "Traceback" not in text and "<html" not in text


def test_a_library_error_is_a_422_without_traceback():
    from medial_denoise.viewer import make_server

    empty = InputShape("empty", np.zeros((10, 10), dtype=bool), "mask")
    srv = make_server([empty])
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        code, ctype, body = _get(srv, "/api/result?input=0")
    finally:
        srv.shutdown()
        srv.server_close()
    assert code == 422 and ctype.startswith("application/json")
    message = json.loads(body)["error"]
    assert message and "Traceback" not in message and 'File "' not in message


def test_cli_prints_the_url_first_and_exits_0_on_ctrl_c(tmp_path):
    from PIL import Image

    from _view_process import view_get

    path = tmp_path / "box.png"
    mask = np.zeros((40, 60), dtype=np.uint8)
    mask[10:30, 10:50] = 255
    Image.fromarray(mask).save(path)
    assert view_get(path, "api/inputs", timeout=30)[0]["name"] == "box"


def test_cli_with_no_readable_input_exits_1(tmp_path):
    from click.testing import CliRunner

    from medial_denoise.cli import main

    missing = tmp_path / "nope.png"
    res = CliRunner().invoke(main, ["view", str(missing), "--no-browser"])
    assert res.exit_code == 1
    assert "nope.png" in res.output and "no input could be read" in res.output


@pytest.mark.parametrize("fmt", ["mask", "axis", "geojson", "svg", "branches", "skeleton"])
@pytest.mark.parametrize(
    ("query", "kwargs"),
    [
        ("threshold=1%25", {"threshold": 0.01}),
        ("threshold=0&restore=0", {"threshold_area": 0.0, "restore": False}),  # a bare area
        ("threshold=25&restoration=paper", {"threshold_area": 25.0, "restoration": "paper"}),
    ],
)
def test_downloads_are_the_files_the_cli_writes(server, tmp_path, fmt, query, kwargs):
    from medial_denoise.io import SUFFIXES, write_outputs

    shape = _shapes()[0]
    status, ctype, body = _get(server, f"/api/download?input=0&format={fmt}&{query}")
    assert status == 200, body[:200]
    (path,) = write_outputs(md.denoise(shape.data, **kwargs), shape, tmp_path, formats=[fmt])
    assert body == path.read_bytes()
    assert path.name == f"box{SUFFIXES[fmt]}"
    assert "json" not in ctype or fmt in ("axis", "geojson")


def test_download_names_the_file_and_refuses_bad_formats(server):
    with urllib.request.urlopen(_url(server, "/api/download?input=1&format=svg"), timeout=30) as r:
        assert r.headers["Content-Disposition"] == 'attachment; filename="ell.svg"'
        assert r.headers["Content-Type"] == "image/svg+xml"
    for query, words in [
        ("input=0", "format"),
        ("input=0&format=exe", "not one of"),
        ("input=0&format=svg&format=mask", "format"),
        ("input=9&format=svg", "input"),
        ("input=0&format=svg&bogus=1", "unknown parameter"),
    ]:
        status, ctype, body = _get(server, f"/api/download?{query}")
        assert 400 <= status < 500 and ctype.startswith("application/json")
        assert words in json.loads(body)["error"] and b"Traceback" not in body


@pytest.mark.parametrize(
    ("query", "kwargs"),
    [
        ("threshold=1%25&chains=all", {"threshold": 0.01, "chains": "all"}),
        (
            "threshold=1%25&follow=heavy&min_gain=1",
            {"threshold": 0.01, "follow": "heavy", "min_gain": 1.0},
        ),
    ],
)
def test_every_restoration_option_reaches_the_library(server, query, kwargs):
    status, _, body = _get(server, f"/api/result?input=0&compact=1&{query}")
    assert status == 200
    got = np.frombuffer(base64.b64decode(json.loads(body)["status"]), dtype=np.uint8)
    np.testing.assert_array_equal(got, md.denoise(_shapes()[0].data, **kwargs).status)
    for bad in ("chains=some", "follow=light", "min_gain=-1", "min_gain=1e9"):
        assert _get(server, f"/api/result?input=0&{bad}")[0] == 400
