"""Fig. 5.8: the CoM the preview servo produces from a Fig. 5.7 ZMP reference, checked against
the analytic cart-table relation p = x - z/g x'' (central differences of the CoM alone)."""
import numpy as np
import pytest

from nao_walk.preview import (PreviewController, PreviewParams, footstep_plan, preview_gains,
                              sample_reference, track_reference, zmp_of_trajectory)

T, Z = 0.01, 0.24


def _fig58(params: PreviewParams):
    plan = footstep_plan(8, 0.06, 0.10, 0.4, start_s=0.5, transition_s=0.02)
    t = np.arange(int(5.5 / T)) * T
    ref = sample_reference(plan, t)
    states, model_zmp = track_reference(preview_gains(params), ref)
    zmp = zmp_of_trajectory(states[:, 0, :], T, Z)
    err = zmp - ref[1:-1]
    tt = t[1:-1]
    # single support, preview settled: > 0.3 s after the start, > 50 ms from a support change
    settled = (tt > 0.3) & np.all(np.abs(tt[:, None] - plan.boundaries[None, :]) > 0.05, axis=1)
    return ref, states, model_zmp, err, settled


def test_fig58_thesis_weights_zmp_of_com_tracks_reference():
    ref, states, model_zmp, err, settled = _fig58(PreviewParams(com_height_m=Z))
    # the servo's own output C X and the ZMP of its CoM agree (exact model, O(T^2) differences)
    assert np.max(np.abs(model_zmp[1:-1] - (err + ref[1:-1]))) < 1e-4
    # thesis weights (R = 1e-4 on the jerk increment) are soft: measured 21 mm (x), 31 mm (y)
    rms = np.sqrt(np.mean(err ** 2, axis=0))
    assert np.max(np.abs(err[settled]), axis=0) == pytest.approx([0.021, 0.031], abs=0.003)
    assert np.all(rms < [0.013, 0.019])
    # the CoM ends at rest over the final ZMP point between the feet
    assert states[-1, 0] == pytest.approx(ref[-1], abs=2e-3)
    assert np.all(np.abs(states[-1, 1]) < 0.01)


def test_fig58_stiff_weights_track_within_4mm():
    # Kajita's weights (Qe = 1, Qx = 0, R = 1e-6): the same servo tracks tightly
    _, _, _, err, settled = _fig58(PreviewParams(com_height_m=Z, qe_weight=1.0, qx_weight=0.0,
                                                 r_weight=1e-6))
    assert np.max(np.abs(err[settled])) < 0.004


def test_constant_reference_is_held():
    # at rest on a constant reference only the truncated preview sum (N = 100) acts:
    # sum_j G_p(j) != -G_x[0] by the tail beyond N, a sub-millimetre drift the integral removes
    ctl = PreviewController(preview_gains(PreviewParams(com_height_m=Z)), n_axes=1)
    ctl.reset([[0.02], [0.0], [0.0]])
    window = np.full((101, 1), 0.02)
    pos = []
    for _ in range(400):
        pos.append(ctl.step(window)[0, 0])
    assert np.max(np.abs(np.array(pos) - 0.02)) < 5e-4
    assert ctl.zmp() == pytest.approx([0.02], abs=5e-5)
