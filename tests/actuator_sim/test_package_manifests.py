"""Every package's package.xml names what its code imports (issue 13): a user who installs a
package by its manifest gets a package that starts."""

import ast
import re
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGES = ("actuator_sim", "actuator_ekf", "actuator_parity", "fdi_fusion")
# import name -> the manifest's key (rosdep keys; ROS packages are their own name)
KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "numba": "python3-numba", "yaml": "python3-yaml",
        "matplotlib": "python3-matplotlib", "filterpy": "python3-filterpy", "rosbags": "python3-rosbags",
        "tqdm": "python3-tqdm", "distributed": "python3-distributed"}


def imports(package: str) -> set[str]:
    names = set()
    for path in (SRC / package / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {package, "__future__"}


@pytest.mark.parametrize("package", PACKAGES)
def test_the_manifest_names_every_import(package):
    manifest = (SRC / package / "package.xml").read_text(encoding="utf-8")
    declared = set(re.findall(r"<(?:exec_)?depend>([^<]+)</(?:exec_)?depend>", manifest))
    missing = sorted(KEYS.get(n, n) for n in imports(package) if KEYS.get(n, n) not in declared)
    assert not missing, f"{package}/package.xml lacks <exec_depend> for {', '.join(missing)}"
