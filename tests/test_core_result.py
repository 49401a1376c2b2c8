"""The result object: built from the stages, pickled, compared, and the error promise."""

import ast
import builtins
import pickle
from pathlib import Path

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.samples import load_sample

SRC = Path(md.__file__).resolve().parent


def _square_with_spur():
    mask = np.zeros((60, 60), dtype=bool)
    mask[10:50, 10:50] = True
    mask[29:31, 50:56] = True
    return mask


SHAPES = {
    "mask": _square_with_spur(),
    "holes": load_sample("holes"),
    "polygon": shapely.Polygon([(0, 0), (10, 0), (10, 4), (0, 4)], [[(2, 1), (3, 1), (3, 2)]]),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
@pytest.mark.parametrize("restore", [True, False])
def test_from_stages_equals_denoise(name, restore):
    shape = SHAPES[name]
    axis = md.build_axis(shape)
    kept = md.prune(axis, threshold=0.01)
    restored = md.restore_features(axis, kept) if restore else None
    res = md.DenoiseResult.from_stages(axis, kept, restored, threshold=0.01, restore=restore)
    ref = md.denoise(shape, threshold=0.01, restore=restore)
    assert res == ref
    assert res.options == ref.options
    np.testing.assert_array_equal(res.status, ref.status)
    if ref.mask is not None:
        np.testing.assert_array_equal(res.mask, ref.mask)
    assert res.geometry.equals(ref.geometry)


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_result_pickles_and_stays_read_only(name):
    res = md.denoise(SHAPES[name], threshold=0.01)
    _ = res.geometry  # a cached value travels too
    back = pickle.loads(pickle.dumps(res))
    assert back == res
    assert back is not res
    assert back.geometry.equals(res.geometry)
    for arr in (back.status, back.centers, back.radii, back.parents, back.axis.neighbors):
        assert not arr.flags.writeable
    if back.mask is not None:
        np.testing.assert_array_equal(back.mask, res.mask)
        assert not back.mask.flags.writeable


def test_results_differing_in_status_or_options_are_not_equal():
    a = md.denoise(SHAPES["mask"], threshold=0.01)
    b = md.denoise(SHAPES["mask"], threshold=0.01, restore=False)
    c = md.denoise(SHAPES["mask"], threshold=0.0)
    assert a != b and a != c and b != c
    assert a != "not a result"


def test_from_stages_rejects_bad_arguments():
    axis = md.build_axis(SHAPES["mask"])
    with pytest.raises(md.InputError, match="kept must have shape"):
        md.DenoiseResult.from_stages(axis, np.ones(3, bool))
    with pytest.raises(md.InputTypeError, match="axis must be an Axis"):
        md.DenoiseResult.from_stages("axis", np.ones(3, bool))
    with pytest.raises(md.InputTypeError, match="not both"):
        md.DenoiseResult.from_stages(
            axis, np.ones(axis.n_nodes, bool), options=md.DenoiseOptions(), threshold=0.1
        )
    with pytest.raises(md.ThresholdError, match="1.5"):
        md.DenoiseResult.from_stages(axis, np.ones(axis.n_nodes, bool), threshold=1.5)


@pytest.mark.parametrize(
    "call",
    [
        lambda: md.prune("x", threshold=0.1),
        lambda: md.restore_features("x", []),
        lambda: md.reconstruct_mask("x"),
        lambda: md.reconstruct_geometry("x"),
        lambda: md.restore_features(md.build_axis(SHAPES["mask"]), [True]),
        lambda: md.reconstruct_mask(md.build_axis(SHAPES["polygon"])),
        lambda: md.DenoiseOptions(direction="up"),
    ],
)
def test_stage_errors_are_library_errors(call):
    with pytest.raises(md.MedialDenoiseError):
        call()


def _builtin_raises(path):
    """(line, name) of every ``raise Builtin(...)`` or ``raise Builtin`` in a source file."""
    names = {n for n in dir(builtins) if isinstance(getattr(builtins, n), type)}
    names = {n for n in names if issubclass(getattr(builtins, n), BaseException)}
    tree = ast.parse(path.read_text(), str(path))
    # A module-level __getattr__ must raise AttributeError for unknown names (PEP 562).
    protocol = {
        id(n)
        for f in tree.body
        if isinstance(f, ast.FunctionDef) and f.name == "__getattr__"
        for n in ast.walk(f)
        if isinstance(n, ast.Raise)
        and isinstance(n.exc, ast.Call)
        and getattr(n.exc.func, "id", None) == "AttributeError"
    }
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and node.exc is not None and id(node) not in protocol:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name) and exc.id in names:
                found.append((node.lineno, exc.id))
    return found


def test_the_scan_finds_a_bare_raise(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("def f():\n    raise ValueError('x')\n\n\ndef g():\n    raise KeyError\n")
    assert _builtin_raises(probe) == [(2, "ValueError"), (6, "KeyError")]


def test_no_bare_builtin_raise_in_the_package():
    bad = [
        f"{p.relative_to(SRC)}:{line}: raise {name}"
        for p in sorted(SRC.rglob("*.py"))
        for line, name in _builtin_raises(p)
    ]
    assert not bad, "raise a MedialDenoiseError subclass instead:\n" + "\n".join(bad)


@pytest.mark.parametrize(
    ("options", "recorded"),
    [
        ({"connectivity": np.int64(2)}, {"connectivity": 2}),
        ({"connectivity": 1.0}, {"connectivity": 1}),
        ({"chains": np.str_("ends")}, {"chains": "ends"}),
        ({"restore": np.bool_(False)}, {"restore": False}),
        ({"restore": 1}, {"restore": True}),
    ],
)
def test_choices_are_recorded_as_plain_python_values(options, recorded, tmp_path):
    """np.int64(2) was recorded as it came, and writing the axis JSON then failed."""
    import json

    from medial_denoise.io import axis_to_json

    res = md.denoise(SHAPES["mask"], **options)
    for name, value in recorded.items():
        got = getattr(res.options, name)
        assert got == value and type(got) is type(value)
    json.dumps(axis_to_json(res))


@pytest.mark.parametrize(
    "options",
    [
        {"connectivity": True},
        {"connectivity": np.bool_(False)},
        {"chains": 1},
        {"restore": 2},
        {"connectivity": np.array([1, 2])},
        {"follow": None},
    ],
)
def test_a_choice_of_another_kind_is_refused(options):
    """True == 1, but connectivity=True was taken as connectivity 1 and recorded as True."""
    (name,) = options
    with pytest.raises(md.InputError, match=f"^{name}=.* is not valid; choose one of"):
        md.denoise(SHAPES["mask"], **options)


def test_a_boundary_leaves_the_callers_views_writeable():
    """Its loops were frozen in place: a caller's view of their own array became read-only."""
    made = md.sample_boundary(SHAPES["mask"])
    mine = np.array(made.loops[0][0])
    view = mine[:]
    b = md.Boundary(
        loops=((view,),),
        spacings=made.spacings,
        polygons=made.polygons,
        image_shape=made.image_shape,
        kind=made.kind,
    )
    assert view.flags.writeable and mine.flags.writeable
    assert not b.loops[0][0].flags.writeable
    np.testing.assert_array_equal(b.loops[0][0], mine)
