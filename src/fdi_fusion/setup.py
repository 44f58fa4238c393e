from glob import glob

from setuptools import find_packages, setup

package_name = "fdi_fusion"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{package_name}"]),
        (f"share/{package_name}", ["package.xml"]),
        (f"share/{package_name}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="FDI team",
    maintainer_email="fdi-team@example.org",
    description="EKF/parity coupling and fault decisions (paper section 5)",
    license="Apache-2.0",
    entry_points={"console_scripts": ["fusion_node = fdi_fusion.nodes.fusion_node:main",
                                      "decision_monitor = fdi_fusion.nodes.decision_monitor:main",
                                      "fusion_report = fdi_fusion.tools.fusion_report:main",
                                      "fdi_analyze = fdi_fusion.tools.fdi_analyze:main",
                                      "fdi_evaluate = fdi_fusion.tools.fdi_evaluate:main",
                                      "fdi_false_alarms = fdi_fusion.tools.fdi_false_alarms:main"]},
)
