"""The MuJoCo anchor model (analysis/mujoco_anchor/) is the Drake plant's vehicle (skipped without MuJoCo).

Two cheap physics facts, < 5 s together:

* the MuJoCo model's total mass equals the Drake plant's, and its 30 x 30 mass matrix at the rest shape
  equals Drake's in the same joints (measured: 1e-16 relative), so bodies, inertias and joint frames match;
* under gravity with the hub held, MuJoCo's arms come to rest where the reduced PCC model's static
  equilibrium is (measured: 4.4e-6 rad at 2 ms, 3.4e-7 rad at 0.5 ms: the compliance of MuJoCo's soft
  equality constraints, whose static violation goes as their time constant (2 h)^2; the chord quartic's
  error, < 2e-7 m, and the residual motion after 4 s, e^-20 of the start, are smaller). The tolerance,
  2e-5 rad, is 4.5x that and 1/1400 of segment 1's gravity sag (27.5 mrad): it catches a wrong spring
  (2k on each revolute, rest q0/2), a wrong mass or lever arm, or a chord relation off by 0.1%.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from analysis.mujoco_anchor.comparison import mass_matrix_check, mujoco_static_sag, reduced_static_sag  # noqa: E402


def test_mass_and_mass_matrix_equal_drake(params):
    m_mj, m_drake, relative = mass_matrix_check(params)
    assert abs(m_mj - m_drake) < 1e-9
    assert abs(m_mj - params.total_mass_kg()) < 1e-9
    assert relative < 1e-12, relative


def test_static_sag_matches_reduced_model(params):
    q_mj = mujoco_static_sag(params)
    q_red = reduced_static_sag(params)
    rest = np.array(params.per_segment("rest_curvature_rad"))
    assert np.abs(q_red - rest).max() > 0.02  # the sag is real: 27.5 mrad on segment 1
    assert np.abs(q_mj - q_red).max() < 2e-5, q_mj - q_red
