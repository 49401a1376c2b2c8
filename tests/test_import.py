import subprocess
import sys


def test_import_is_light_and_warning_free():
    code = (
        "import sys, medial_denoise; "
        "heavy = [m for m in ('matplotlib', 'networkx', 'click', 'skimage', 'skan', "
        "'scipy.spatial', 'scipy.sparse') if m in sys.modules]; "
        "print(','.join(heavy))"
    )
    out = subprocess.run(
        [sys.executable, "-Werror", "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "", f"imported eagerly: {out.stdout.strip()}"
