"""``--max-slope`` and ``--ligature`` take a number greater than 0, or ``none`` (test off)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from medial_denoise.cli.main import main


@pytest.fixture
def args(tmp_path):
    mask = np.zeros((40, 70), dtype=bool)
    mask[8:32, 8:60] = True
    mask[18:22, 60:66] = True
    np.save(tmp_path / "m.npy", mask)
    return ["denoise", str(tmp_path / "m.npy"), "-o", str(tmp_path), "-f", "axis", "-q"]


def _options(args, tmp_path, extra):
    res = CliRunner().invoke(main, [*args, *extra])
    assert res.exit_code == 0, res.output
    return json.loads((tmp_path / "m.axis.json").read_text())["options"]


@pytest.mark.parametrize("flag", ["--max-slope", "--ligature"])
@pytest.mark.parametrize(
    ("text", "value"), [("none", None), ("None", None), (" NONE ", None), ("0.9", 0.9), ("2", 2.0)]
)
def test_a_number_or_none_is_recorded(args, tmp_path, flag, text, value):
    opts = _options(args, tmp_path, [flag, text])
    assert opts[flag[2:].replace("-", "_")] == value


@pytest.mark.parametrize("flag", ["--max-slope", "--ligature"])
@pytest.mark.parametrize("text", ["0", "-1", "inf", "nan", "abc", "", "nothing"])
def test_anything_else_is_a_usage_error_naming_the_option(args, flag, text):
    res = CliRunner().invoke(main, [*args, flag, text])
    assert res.exit_code == 2
    assert flag in res.output and "greater than 0" in res.output
    assert "Traceback" not in res.output
    # the message names both things the option takes
    (line,) = [line for line in res.output.splitlines() if "Invalid value" in line]
    assert f"{flag}': {text!r} is not a number greater than 0 or 'none' (" in line, line


@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_batch_says_none_too(args, command):
    args = [command, *args[1:]]
    res = CliRunner().invoke(main, [*args, "--max-slope", "abc"])
    assert res.exit_code == 2
    assert "'abc' is not a number greater than 0 or 'none'" in res.output


def test_a_plain_positive_option_does_not_offer_none(args):
    res = CliRunner().invoke(main, [*args, "--spacing", "abc"])
    assert res.exit_code == 2
    assert "is not a number greater than 0" in res.output and "none" not in res.output


@pytest.mark.parametrize("name", ["max_slope", "ligature"])
def test_the_default_is_the_librarys(args, tmp_path, name):
    import medial_denoise as md

    assert _options(args, tmp_path, [])[name] == getattr(md.DenoiseOptions(), name)
