"""The gallery script (docs/make_gallery.py) still runs: one figure of a shipped sample."""

import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import medial_denoise as md
from medial_denoise.samples import load_sample

DOCS = Path(__file__).resolve().parent.parent / "docs"
if str(DOCS) not in sys.path:
    sys.path.insert(0, str(DOCS))

import make_gallery  # noqa: E402


@pytest.fixture(scope="module")
def figure(tmp_path_factory):
    path = tmp_path_factory.mktemp("gallery") / "rect.png"
    mask = load_sample("noisy-rectangle")
    return path, mask, make_gallery.make_figure(mask, threshold=0.02, path=path, title="t")


def test_figure_is_a_small_palette_png(figure):
    path, mask, _ = figure
    with Image.open(path) as im:
        assert im.format == "PNG" and im.mode == "P"
        assert im.width > 400 and im.height > 200
    assert path.stat().st_size < 100_000


def test_figure_compares_defaults_with_the_paper_rule(figure):
    _, mask, results = figure
    assert list(results) == list(make_gallery.RULES)
    assert results["defaults"] == md.denoise(mask, threshold=0.02)
    paper = results["paper's rule"].options
    assert (paper.restoration, paper.direction, paper.tolerance) == ("segment", "segment", 0.0)
    assert paper.limb_length is None
    # same axis and pruning; only restoration differs
    a, b = results.values()
    np.testing.assert_array_equal(a.status == 1, b.status == 1)
    assert not np.array_equal(a.status, b.status)


def test_every_example_has_a_caption_and_a_paper_threshold():
    names = [ex.name for ex in make_gallery.EXAMPLES]
    assert len(set(names)) == len(names)
    assert set(make_gallery.CAPTIONS) == set(names)
    assert all(0 < ex.threshold < 0.05 for ex in make_gallery.EXAMPLES)


def test_missing_mpeg7_is_skipped(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(make_gallery, "MPEG7", tmp_path / "absent")
    ex = next(ex for ex in make_gallery.EXAMPLES if ex.needs_data)
    assert make_gallery.run_example(ex, tmp_path) is None
    assert make_gallery.main(["--only", ex.name, "--out", str(tmp_path)]) == 0
    assert f"skipped {ex.name}" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.png"))


@pytest.fixture(scope="module")
def page(tmp_path_factory, figure):
    folder = tmp_path_factory.mktemp("page")
    path = folder / "gallery" / "rect.png"
    path.parent.mkdir()
    path.write_bytes(figure[0].read_bytes())
    ex = next(ex for ex in make_gallery.EXAMPLES if ex.name == "noisy-rectangle")
    rows = {"defaults": dict.fromkeys(("nodes", "kept", "restored", "pruned"), 7)}
    rows["defaults"].update(specks=1, holes_filled=2, holes_left=3)
    make_gallery.write_page([(ex, {"path": path, "rows": rows})], path=folder / "gallery.md")
    return (folder / "gallery.md").read_text(encoding="utf-8")


@pytest.mark.parametrize(
    "name", ["restoration", "tolerance", "chains", "max_slope", "min_spread", "limb_length"]
)
@pytest.mark.parametrize("run", ["defaults", "paper"])
def test_page_names_the_settings_each_run_used(page, name, run):
    # "defaults" means md.denoise's defaults now, not those of the day the page was written
    kw = {"restoration": "paper"} if run == "paper" else {}
    value = getattr(md.DenoiseOptions(**kw), name)
    intro = page.split("## ", 1)[0]
    assert f"`{name}={value!r}`" in intro


def test_page_lists_counts(page):
    assert "| defaults | 7 | 7 | 7 | 7 | 1 | 2 | 3 |" in page
    assert "python docs/make_gallery.py" in page
