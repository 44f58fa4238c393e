"""parity_node's parameters (ROS-free) and the residual generator they describe.

One definition for the node (which declares them) and the offline pipeline (which resolves the
same values from the same files, :func:`actuator_sim.param_spec.resolve`): families, alarm
limits and their scale, forgetting factors, design orders, the re-design rules.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from actuator_sim.coupling_horizon import HORIZON_WAIT_PARAM
from actuator_sim.param_spec import Param

from .design import FAMILIES, Design, DesignOptions
from .design_cache import nominal_design
from .evaluation import Threshold
from .generator import GeneratorOptions, ResidualGenerator
from .model_input import ModelInputOptions
from .thresholds_io import default_thresholds_path, load

NODE_NAME = "parity_node"
CONFIG = ("actuator_parity", "parity.yaml")

PARAMS = [
    Param("families", list(FAMILIES), "Residual families to run (primary, secondary, nonlinear, set_of_models)",
          read_only=True),
    Param("sample_rate", 1000.0, "Nominal measurement rate (Hz)", 10.0, 20000.0, read_only=True),
    Param("batch_period", 0.001, "The data flow takes its queued measurements at most every this many seconds "
          "(0 = at each arrival; each wake-up costs CPU, each period adds up to its length to the latency)",
          0.0, 0.1, read_only=True),
    HORIZON_WAIT_PARAM,
    Param("publish_every", 1, "Publish the residual frame of every N-th sample", 1, 1000),
    Param("statistics_every", 20, "Publish the statistics frame (raw residuals, means, variances) of every N-th "
          "sample (0 = never)", 0, 100000),
    Param("thresholds_file", "", "YAML file of alarm limits ('' = the package's config/parity_thresholds.yaml)",
          read_only=True),
    Param("threshold_scale", 1.0, "Factor on every alarm limit", 0.1, 100.0),
    Param("primary.forgetting", 0.99, "Forgetting factor of the recursive mean/variance (primary)", 0.5, 0.99999,
          read_only=True),
    Param("secondary.forgetting", 0.95, "Forgetting factor (secondary)", 0.5, 0.99999, read_only=True),
    Param("nonlinear.forgetting", 0.99, "Forgetting factor (nonlinear)", 0.5, 0.99999, read_only=True),
    Param("set_of_models.forgetting", 0.99, "Forgetting factor (set of models)", 0.5, 0.99999, read_only=True),
    Param("transient_hold", 2.0, "Windows after a fast transient (a coil voltage jump, the spool moving fast: "
          "actuator_sim.ddv's rule) through which the residual statistics hold (0 = never)", 0.0, 20.0,
          read_only=True),
    Param("design.primary_order", 4, "Parity window order s of the equivalent-coil relations", 2, 8,
          read_only=True),
    Param("design.set_order", 3, "Parity window order s of the set-of-models relations", 1, 6, read_only=True),
    Param("redesign_threshold", 0.05, "Relative change of the coils' mean resistance in /fdi/parity_model beyond "
          "which the node re-designs (for the mean; each lane's difference and anything below it are corrected in "
          "the coil voltages; 0 = every model)", 0.0, 1.0, read_only=True),
    Param("redesign_min_interval", 5.0, "Minimum sample time between the starts of two re-designs from "
          "/fdi/parity_model (s)", 0.0, 3600.0, read_only=True),
    Param("redesign_warmup", 5.0, "Time constants 1/(1 - forgetting) of the slowest statistic for which a "
          "re-design runs beside the installed one before it takes over with its own statistics", 0.5, 50.0,
          read_only=True),
    Param("redesign_delay", 5.0, "Sample time from a re-design's start to its installation (s): longer than a "
          "design takes, so that the node and the offline analysis install it at the same sample", 0.0, 600.0,
          read_only=True),
]


@dataclass
class ParitySetup:
    """What parity_node runs, built from its parameter values."""

    gen: ResidualGenerator
    thresholds: dict[str, Threshold]  # the file's limits (before threshold_scale)
    thresholds_path: Path
    thresholds_meta: dict
    design_options: DesignOptions
    model_options: ModelInputOptions


def design_options(v: dict[str, Any]) -> DesignOptions:
    return DesignOptions(sample_time=1.0 / v["sample_rate"], primary_order=v["design.primary_order"],
                         set_order=v["design.set_order"])


def scaled(thresholds: dict[str, Threshold], names: tuple[str, ...], scale: float) -> dict[str, Threshold]:
    """The limits of the residuals in ``names``, each multiplied by ``scale``."""
    return {n: Threshold(t.mean_limit * scale, t.variance_limit * scale) for n, t in thresholds.items() if n in names}


def build(v: dict[str, Any], background: bool = False, initial: Design | None = None,
          implementation: str = "compiled") -> ParitySetup:
    """The generator of parity_node for parameter values ``v`` (``background``: re-designs in a
    worker thread, as the node does; ``initial``: a design already made for these options)."""
    path = Path(v["thresholds_file"]) if v["thresholds_file"] else default_thresholds_path()
    thresholds, meta = load(path)
    options = design_options(v)
    gen = ResidualGenerator(initial or nominal_design(options), {}, GeneratorOptions(
        families=tuple(v["families"]), forgetting={f: v[f"{f}.forgetting"] for f in FAMILIES},
        sample_time=1.0 / v["sample_rate"], redesign_threshold=v["redesign_threshold"],
        transient_hold=v["transient_hold"], redesign_warmup=v["redesign_warmup"], implementation=implementation))
    gen.set_thresholds(scaled(thresholds, gen.names, v["threshold_scale"]))
    return ParitySetup(gen, thresholds, path, meta, options, ModelInputOptions(
        redesign_min_interval=v["redesign_min_interval"], redesign_delay=v["redesign_delay"], background=background))
