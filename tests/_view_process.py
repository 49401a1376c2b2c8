"""Run ``medial-denoise view`` as the command line starts it, for the viewer tests."""

import json
import signal
import subprocess
import sys
import urllib.request


def view_get(path, endpoint, *flags, timeout=60):
    """Start ``medial-denoise view PATH FLAGS``, GET `endpoint`, stop it with Ctrl-C.

    Checks on the way that the first line printed is the loopback URL (ending in ``/``),
    that Ctrl-C ends the viewer with exit code 0 and that nothing on stderr is a traceback.
    Returns the endpoint's JSON document.
    """
    code = "from medial_denoise.cli import main; main()"
    args = [sys.executable, "-c", code, "view", str(path), *flags, "--no-browser", "--port", "0"]
    with subprocess.Popen(
        args,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a child of a background job inherits SIGINT ignored; give it Ctrl-C's default
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    ) as proc:
        try:
            url = proc.stdout.readline().strip()
            assert url.startswith("http://127.0.0.1:") and url.endswith("/"), proc.stderr.read()
            with urllib.request.urlopen(url + endpoint, timeout=timeout) as resp:
                doc = json.loads(resp.read())
            proc.send_signal(signal.SIGINT)
            assert proc.wait(timeout=30) == 0
            assert "Traceback" not in proc.stderr.read()
        finally:
            proc.kill()
    return doc
