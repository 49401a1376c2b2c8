"""A local web page to choose the threshold interactively (``medial-denoise view``).

:mod:`.server` serves the page and a JSON API, :mod:`.session` caches the axis of each input
so that a threshold change only prunes and restores, :mod:`.params` checks the API's query.
"""

from .server import make_server

__all__ = ["make_server"]
