import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from nao_walk.description.params import ParamsError
from nao_walk.lipm.phase import LipmParams
from nao_walk.preview.cart_table import CartTableError
from nao_walk.preview.preview_gains import PreviewParams, augmented_system, preview_gains


def test_thesis_defaults_are_shipped():
    p = PreviewParams()
    assert (p.sample_time_s, p.horizon_steps, p.r_weight, p.qx_weight, p.qe_weight) == \
        (0.01, 100, 1e-4, 0.01, 0.25)
    assert p.com_height_m == LipmParams().com_height_m


def test_gains_satisfy_the_riccati_solution_and_are_stable():
    p = PreviewParams(com_height_m=0.24)
    g = preview_gains(p)
    at, bt = augmented_system(p.model)
    ric = solve_discrete_are(at, bt, np.diag([0.25, 0.01, 0.01, 0.01]), np.array([[1e-4]]))
    k = np.linalg.solve(1e-4 + bt.T @ ric @ bt, bt.T @ ric @ at)[0]
    assert g.integral == pytest.approx(k[0])
    assert g.state == pytest.approx(k[1:])
    assert g.spectral_radius < 1.0
    # G_p(1) = -G_i, preview weights decay over the horizon
    assert g.preview[0] == pytest.approx(-g.integral)
    assert g.preview.size == 100
    assert abs(g.preview[-1]) < 0.02 * abs(g.preview[0])


def test_from_dict_rejects_unknown_keys_and_bad_values():
    assert PreviewParams.from_dict({'horizon_steps': 50}).horizon_steps == 50
    with pytest.raises(ParamsError):
        PreviewParams.from_dict({'horizon': 50})
    with pytest.raises(CartTableError):
        PreviewParams(r_weight=0.0)
    with pytest.raises(CartTableError):
        PreviewParams(horizon_steps=0)
