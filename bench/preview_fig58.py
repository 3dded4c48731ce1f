"""Thesis Fig. 5.8: CoM from a ZMP reference by cart-table preview control (no ROS, no sim).

Reference as Fig. 5.7 (step 60 mm, 2.5 Hz, ZMP alternating at +-50 mm), weights from
``config/preview.yaml`` (thesis: T = 10 ms, N = 100, R = 1e-4, Qx = 0.01 I, Qe = 0.25) at the
Fig. 5.8 height z = 0.24 m unless ``--com-height``. Plots reference, CoM and the ZMP of the CoM
(eq. 5.1 from its central second difference) for x and y, prints the ZMP error.

Usage: python bench/preview_fig58.py [--out runs/preview_fig58.png] [--com-height 0.24]
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from nao_walk.preview import (PreviewParams, footstep_plan, preview_gains,  # noqa: E402
                              sample_reference, track_reference, zmp_of_trajectory)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='runs/preview_fig58.png')
    ap.add_argument('--com-height', type=float, default=0.24)
    args = ap.parse_args(argv)
    params = replace(PreviewParams(),
                     com_height_m=args.com_height)
    T = params.sample_time_s
    plan = footstep_plan(8, 0.06, 0.10, 0.4, start_s=0.5, transition_s=0.02)
    t = np.arange(int(5.5 / T)) * T
    ref = sample_reference(plan, t)
    states, _ = track_reference(preview_gains(params), ref)
    com = states[:, 0, :]
    zmp = zmp_of_trajectory(com, T, params.com_height_m, params.gravity_mps2)
    err = zmp - ref[1:-1]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, i, name in zip(axes, (0, 1), ('x', 'y')):
        ax.plot(t, ref[:, i], 'k--', lw=1, label='ZMP reference')
        ax.plot(t, com[:, i], 'b', label='CoM (preview control)')
        ax.plot(t[1:-1], zmp[:, i], 'r', lw=0.8, label='ZMP of the CoM (eq. 5.1)')
        ax.set_ylabel(f'{name} [m]')
        ax.grid(alpha=0.3)
    axes[0].legend(loc='upper left', fontsize=8)
    axes[1].set_xlabel('t [s]')
    fig.suptitle(f'Fig. 5.8: T={T * 1e3:.0f} ms, z={params.com_height_m} m, '
                 f'N={params.horizon_steps}, R={params.r_weight:g}, Qx={params.qx_weight:g} I, '
                 f'Qe={params.qe_weight:g}', fontsize=9)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    rms = np.sqrt(np.mean(err ** 2, axis=0))
    print(f'ZMP error (ZMP of CoM - reference): max x {np.max(np.abs(err[:, 0])) * 1e3:.1f} mm, '
          f'y {np.max(np.abs(err[:, 1])) * 1e3:.1f} mm; rms x {rms[0] * 1e3:.1f} mm, '
          f'y {rms[1] * 1e3:.1f} mm')
    print(out)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
