"""The ``medial-denoise`` command line: a thin click layer over the library.

Subcommands live in one module each (:mod:`.denoise`, :mod:`.demo`); options shared between
them in :mod:`.options`. Run ``medial-denoise --help``.
"""

from .main import main

__all__ = ["main"]
