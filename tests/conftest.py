"""Unit tests import the cores from the source tree (src/<pkg>), so they run without a rebuild;
the shell integration tests exercise the installed packages."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for pkg in sorted((ROOT / "src").iterdir()):
    if (pkg / "package.xml").is_file():
        sys.path.insert(0, str(pkg))
