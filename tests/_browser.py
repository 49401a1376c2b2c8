"""Shared by the browser tests: Debian's chromium driven by Playwright, or a skip.

Importing this skips the importing test module unless the ``playwright`` package (extra
``view-test``) and ``/usr/bin/chromium`` are both there; browsers are never downloaded (no
``playwright install``).
"""

import os

import pytest

CHROMIUM = "/usr/bin/chromium"
sync_api = pytest.importorskip("playwright.sync_api")
if not os.access(CHROMIUM, os.X_OK):
    pytest.skip(f"{CHROMIUM} is not installed", allow_module_level=True)
