"""Check an SVG file with expat before svgelements parses it: safety and size limits.

svgelements parses with :mod:`xml.etree.ElementTree`, which expands the entities a
``<!DOCTYPE>`` declares (the "billion laughs" bomb) and recurses into ``<use>`` references
without a limit. This pre-pass reads the bytes once with expat and refuses, before anything
else is done:

* malformed XML (the message gives expat's reason, line and column);
* any entity declaration (``<!ENTITY ...>``) and any external entity reference: entities are
  never expanded (a plain ``<!DOCTYPE svg PUBLIC ...>`` without entities is fine);
* a root element that is not ``<svg>``, or a drawing that medial-denoise wrote (its root
  has ``data-affine``: the ``svg`` output, which would otherwise be read back as a shape);
* more than `max_elements` elements, counting those that ``<use>`` references bring in
  (computed on the reference graph, without expanding it); a ``<use>`` that references
  itself, directly or through others;
* elements nested deeper than `max_depth`;
* more than `max_path_chars` characters of path data (``d`` and ``points`` attributes),
  which svgelements would otherwise parse for minutes.
"""

from __future__ import annotations

import xml.parsers.expat

from ..errors import ReadError

__all__ = ["MAX_DEPTH", "MAX_ELEMENTS", "MAX_PATH_CHARS", "scan_svg"]

#: Default cap on the elements of a document (``<use>`` references expanded).
MAX_ELEMENTS = 50_000
#: Default cap on the nesting depth of elements.
MAX_DEPTH = 200
#: Default cap on the characters of path data (``d`` and ``points`` attributes), about
#: half a million path segments.
MAX_PATH_CHARS = 4 * 2**20

_SVG_NS = "http://www.w3.org/2000/svg"
_XLINK_HREF = "http://www.w3.org/1999/xlink href"


class _Refused(Exception):
    """Raised inside expat's callbacks to stop the parse with a message."""


def _local(name):
    return name.rsplit(" ", 1)[-1]


def scan_svg(
    data, *, where, max_elements=MAX_ELEMENTS, max_depth=MAX_DEPTH, max_path_chars=MAX_PATH_CHARS
):
    """Check the bytes of an SVG document; return the number of elements it expands to.

    Parameters
    ----------
    data : bytes
        The whole file.
    where : str
        How to name the file in messages (its path).
    max_elements, max_depth, max_path_chars : int, optional
        The caps described in the module docstring.

    Returns
    -------
    int
        The number of elements, with those brought in by ``<use>`` counted each time.

    Raises
    ------
    ReadError
        When the document is refused (see the module docstring); the message is one line
        and starts with `where`.

    Examples
    --------
    >>> scan_svg(b'<svg xmlns="http://www.w3.org/2000/svg"><rect width="1" height="1"/></svg>',
    ...          where="a.svg")
    2
    >>> from medial_denoise.errors import ReadError
    >>> try:
    ...     scan_svg(b'<!DOCTYPE svg [<!ENTITY a "x">]><svg/>', where="a.svg")
    ... except ReadError as exc:
    ...     print(exc)
    a.svg: the DOCTYPE declares the XML entity 'a'; entities are refused (never expanded)
    """
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    parser.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    frames = [[0, [], None]]  # per open element: [element count of its subtree, use targets in it]
    defs = {}  # id -> (count, targets) of the element's subtree (the last one wins)
    state = {"elements": 0, "path_chars": 0, "root": None}

    def on_entity(name, *args):
        raise _Refused(
            f"the DOCTYPE declares the XML entity {name!r}; entities are refused (never expanded)"
        )

    def on_unparsed_entity(name, *args):
        on_entity(name)

    def on_external_ref(*args):
        raise _Refused("references an external entity; entities are refused (never expanded)")

    def on_skipped_entity(name, is_parameter):
        raise _Refused(f"references the undeclared entity {name!r}; entities are refused")

    def on_start(name, attrs):
        state["elements"] += 1
        if state["root"] is None:
            state["root"] = name
            if "data-affine" in attrs:  # the root of medial_denoise.io.svg's drawings
                raise _Refused(
                    "is a drawing written by medial-denoise (its svg output), not an input shape"
                )
        if state["elements"] > max_elements:
            raise _Refused(f"more than {max_elements} elements; the cap is {max_elements}")
        if len(frames) > max_depth:
            raise _Refused(f"elements nested deeper than {max_depth} levels")
        targets = []
        local = _local(name)
        if local == "use":
            href = attrs.get("href", attrs.get(_XLINK_HREF))
            if href is not None:
                targets.append(href[1:])  # svgelements looks the id up this way
        elif local in ("path", "polygon", "polyline"):
            state["path_chars"] += len(attrs.get("d", "")) + len(attrs.get("points", ""))
            if state["path_chars"] > max_path_chars:
                raise _Refused(
                    f"more than {max_path_chars} characters of path data; "
                    f"the cap is {max_path_chars}"
                )
        frames.append([1, targets, attrs.get("id")])

    def on_end(name):
        count, targets, ident = frames.pop()
        if ident is not None:
            defs[ident] = (count, tuple(targets))
        parent = frames[-1]
        parent[0] += count
        parent[1].extend(targets)

    parser.EntityDeclHandler = on_entity
    parser.UnparsedEntityDeclHandler = on_unparsed_entity
    parser.ExternalEntityRefHandler = on_external_ref
    parser.SkippedEntityHandler = on_skipped_entity
    parser.StartElementHandler = on_start
    parser.EndElementHandler = on_end
    try:
        parser.Parse(data, True)
    except _Refused as exc:
        raise ReadError(f"{where}: {exc}") from None
    except xml.parsers.expat.ExpatError as exc:
        reason = xml.parsers.expat.ErrorString(exc.code)
        raise ReadError(
            f"{where}: malformed XML ({reason} at line {exc.lineno}, column {exc.offset + 1})"
        ) from None
    except (ValueError, LookupError) as exc:  # an unknown encoding, a NUL in the data
        raise ReadError(f"{where}: cannot read the XML ({' '.join(str(exc).split())})") from None
    root = state["root"]
    if root is None or _local(root) != "svg" or (" " in root and not root.startswith(_SVG_NS)):
        shown = "none" if root is None else f"<{_local(root)}>"
        raise ReadError(f"{where}: not an SVG document (the root element is {shown}, not <svg>)")
    count, targets = frames[0][0], frames[0][1]
    return _expanded(targets, defs, where=where, max_elements=max_elements, count=count)


def _expanded(targets, defs, *, where, max_elements, count):
    """Elements that the ``<use>`` references `targets` bring in, refusing cycles and excess."""
    sizes = {}  # id -> elements its subtree expands to
    for target in targets:
        count += _size(target, defs, sizes, where=where)
        if count > max_elements:
            raise ReadError(
                f"{where}: its <use> references expand it to more than {max_elements} "
                f"elements; the cap is {max_elements}"
            )
    return count


def _size(start, defs, sizes, *, where):
    """Expanded size of the subtree with id `start`: a depth-first walk, without recursion."""
    if start not in defs:
        return 0
    if start in sizes:
        return sizes[start]
    stack, open_ids = [(start, iter(defs[start][1]))], {start}
    while stack:
        ident, pending = stack[-1]
        for target in pending:
            if target not in defs or target in sizes:
                continue
            if target in open_ids:
                raise ReadError(f"{where}: its <use> references form a cycle at id {target!r}")
            open_ids.add(target)
            stack.append((target, iter(defs[target][1])))
            break
        else:
            stack.pop()
            open_ids.discard(ident)
            count, targets = defs[ident]
            total = count + sum(sizes.get(t, 0) for t in targets)
            sizes[ident] = min(total, 2**62)  # saturate; the caller refuses it anyway
    return sizes[start]
