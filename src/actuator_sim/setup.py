from glob import glob

from setuptools import find_packages, setup

package_name = "actuator_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{package_name}"]),
        (f"share/{package_name}", ["package.xml"]),
        (f"share/{package_name}/config", glob("config/*.yaml")),
        (f"share/{package_name}/scenarios", glob("scenarios/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="FDI team",
    maintainer_email="fdi-team@example.org",
    description="Actuator plant model, faults, simulator node, bag recorder and offline simulation",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "sim_node = actuator_sim.nodes.sim_node:main",
            "replay_node = actuator_sim.nodes.replay_node:main",
            "bag_recorder = actuator_sim.nodes.bag_recorder:main",
            "sim_monitor = actuator_sim.nodes.sim_monitor:main",
            "sim_param = actuator_sim.tools.sim_param:main",
            "simulate = actuator_sim.tools.simulate:main",
            "bag_summary = actuator_sim.tools.bag_summary:main",
        ],
    },
)
