import numpy as np
import pytest

from actuator_sim import ddv
from actuator_sim.parameters import CYLINDER, DDV, RAM, reference_checks


def test_reference_set_meets_the_design_checks():
    c = reference_checks()
    assert c["common_mode_time_constant_s"] == pytest.approx(4.5e-3)
    assert c["magnetic_spring_N_per_m"] == pytest.approx(4.0e4)
    assert c["net_spool_stiffness_N_per_m"] > 0  # the centring spring beats the magnetic spring
    assert c["full_stroke_current_per_coil_A"] == pytest.approx(1.4, rel=0.05)
    assert c["spool_natural_frequency_Hz"] == pytest.approx(170, rel=0.05)
    assert c["back_emf_damping_N_s_per_m"] == pytest.approx(160.0)
    assert c["no_load_ram_rate_m_per_s"] == pytest.approx(0.12, rel=0.05)
    assert c["stall_force_per_system_N"] == pytest.approx(30e3, rel=0.02)
    assert c["hydraulic_natural_frequency_Hz"] == pytest.approx(65, rel=0.1)
    assert c["leakage_at_half_supply_l_per_min"] == pytest.approx(0.06, rel=0.05)


def test_vector_order_matches_what_the_model_unpacks():
    # ddv.derivatives unpacks the first N_MODEL_PARAMS entries positionally
    assert DDV.names[:ddv.N_MODEL_PARAMS] == (
        "coil_resistance_1", "coil_resistance_2", "coil_resistance_3", "coil_resistance_4",
        "leakage_inductance", "main_inductance", "eddy_time_constant", "force_constant",
        "magnetic_stiffness", "spool_mass", "spring_stiffness", "flow_force_gain", "viscous_damping",
        "coulomb_friction", "friction_velocity", "spool_stroke", "stop_stiffness", "stop_damping")
    assert CYLINDER.names[:7] == ("inner_leakage", "flow_coefficient", "bulk_modulus",
                                  "overlap_1", "overlap_2", "overlap_3", "overlap_4")
    for pset in (DDV, CYLINDER, RAM):
        pset.validate(pset.default())


def test_out_of_range_and_non_finite_parameters_are_rejected_with_their_name():
    with pytest.raises(ValueError, match=r"ddv.coil_resistance_2 = -1 ohm is outside"):
        DDV.vector(coil_resistance_2=-1.0)
    p = CYLINDER.default()
    p[CYLINDER.idx("bulk_modulus")] = np.nan
    with pytest.raises(ValueError, match="bulk_modulus = nan is not finite"):
        CYLINDER.validate(p)
    with pytest.raises(KeyError, match="no parameter 'resistance'"):
        DDV.vector(resistance=1.0)
