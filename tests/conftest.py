"""Unit tests import the cores from the source files, so they run without a rebuild.

Where ``ros2_ws/setup.sh`` has built the workspace (``colcon build --symlink-install``), they
import them through the build tree's links (``ros2_ws/build/<pkg>/<pkg>`` -> ``src/<pkg>/<pkg>``),
the paths the nodes import: numba keys its cache on a kernel's file path, so the kernels
setup.sh compiled for the nodes serve the unit tests too (no second compilation). Without such a
build they import ``src/<pkg>`` directly. The shell integration tests start the installed nodes.
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for pkg in sorted((ROOT / "src").iterdir()):
    if (pkg / "package.xml").is_file():
        linked = ROOT / "ros2_ws" / "build" / pkg.name
        source = linked if (linked / pkg.name).is_symlink() and (linked / pkg.name).resolve() == pkg / pkg.name \
            else pkg
        sys.path.insert(0, str(source))
