"""Kinematics benchmark (run on purpose, not a test): per-call median and p99 on this machine.

    .venv/bin/python bench/kinematics.py [--calls N]

Rows: FK of all links/frames + CoM (nao_walk.kinematics.body); one leg IK; both legs with the shared
HipYawPitch; arm IK; unreachable-target variants; and the walking-cycle set
(FK+CoM + both legs) × 3 correction iterations, target ≤ 0.3 ms; the whole-body IK of the
kinematics node (WholeBodyIk) on reachable walking targets and on unreachable targets (CoM too
high / too far, swing foot too far), whose work is bounded (last row: the worst call, with the
machine's load average, which these figures depend on).
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time

import numpy as np

from nao_walk.kinematics.arm_ik import ArmIk
from nao_walk.kinematics.body import Kinematics
from nao_walk.description import transforms as tf
from nao_walk.kinematics.leg_ik import LEG_JOINTS, LegIk
from nao_walk.kinematics.walk_kinematics import standing_posture
from nao_walk.kinematics.whole_body_ik import BodyTargets, WholeBodyIk
from nao_walk.description.robot_model import RobotModel


def _stats(fn, args_list, repeat: int = 1):
    times = []
    for args in args_list:
        for _ in range(repeat):
            t0 = time.perf_counter_ns()
            fn(*args)
            times.append(time.perf_counter_ns() - t0)
    arr = np.array(times) / 1e3
    return float(np.median(arr)), float(np.percentile(arr, 99)), len(arr)


def _walk_postures(kin, rng, n):
    """Standing/walking-like postures: bent knees, small random hip/ankle motion."""
    out = []
    for _ in range(n):
        m = {}
        for side, sign in (('L', 1.0), ('R', -1.0)):
            knee = rng.uniform(0.6, 1.2)
            m[f'{side}KneePitch'] = knee
            m[f'{side}HipPitch'] = -0.5 * knee + rng.uniform(-0.1, 0.1)
            m[f'{side}AnklePitch'] = -0.5 * knee + rng.uniform(-0.1, 0.1)
            m[f'{side}HipRoll'] = sign * rng.uniform(-0.05, 0.1)
            m[f'{side}AnkleRoll'] = -m[f'{side}HipRoll']
            m[f'{side}ElbowRoll'] = -sign * 0.4
        m['LHipYawPitch'] = m['RHipYawPitch'] = rng.uniform(-0.2, 0.0)
        out.append(kin.vector(m))
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--calls', type=int, default=2000, help='calls per row (default 2000)')
    args = parser.parse_args(argv)
    n = args.calls
    model = RobotModel.load()
    kin = Kinematics(model)
    legs = LegIk(model)
    legs_local = LegIk(model, unreachable='local')
    legs_clamp = LegIk(model, unreachable='clamp')
    arms = ArmIk(model)
    rng = np.random.default_rng(0)
    postures = _walk_postures(kin, rng, n)
    soles = [kin.frames(q, ['l_sole', 'r_sole']) for q in postures]
    pairs = [(f['l_sole'], f['r_sole']) for f in soles]

    def fk_com(q):
        world = kin.forward_array(q)
        return kin.com(q, frames=world)

    leg_idx = np.array([kin.joint_names.index(j) for j in LEG_JOINTS['left'] + LEG_JOINTS['right']])

    def cycle(q, pose_l, pose_r):
        # one 10 ms walking cycle: 3 correction iterations of FK+CoM (measured/hypothetical angles)
        # and both legs' IK (support leg first), writing the leg angles back into q
        for _ in range(3):
            fk_com(q)
            res = legs.solve_legs(pose_l, pose_r, 'left')
            q = q.copy()
            q[leg_idx] = np.concatenate([res.left.angles, res.right.angles])
        return q

    lo_arm = {s: np.array(arms.geometry[s].lower) for s in ('left', 'right')}
    hi_arm = {s: np.array(arms.geometry[s].upper) for s in ('left', 'right')}
    arm_targets = []
    for i in range(max(200, n // 10)):
        side = ('left', 'right')[i % 2]
        pose = arms.forward(rng.uniform(lo_arm[side], hi_arm[side]), side, 'hand')
        arm_targets.append((pose, side))
    far = [(p.copy(), s) for p, s in arm_targets[:50]]
    for p, _ in far:
        p[:3, 3] *= 3.0
    leg_far = []
    for pl, _ in pairs[:100]:
        t = pl.copy()
        t[2, 3] -= 0.1          # 10 cm below the reachable sole height
        leg_far.append((t, 'left'))

    wbik = WholeBodyIk(kin)
    stand = standing_posture()
    wb_reach, wb_far = [], []
    for _ in range(max(50, n // 20)):
        side = ('left', 'right')[int(rng.integers(2))]
        s = 1.0 if side == 'left' else -1.0
        swing = tf.translation([rng.uniform(-0.05, 0.05), -s * 0.1, rng.uniform(0.0, 0.02)])
        wb_reach.append((BodyTargets(side, (rng.uniform(-0.01, 0.03), -s * rng.uniform(0.0, 0.1),
                                            0.26), swing), stand))
        com_far = [(rng.uniform(-0.05, 0.05), -s * 0.05, rng.uniform(0.35, 1.0)),
               (rng.uniform(0.12, 0.25), -s * 0.05, 0.26),
               (rng.uniform(-0.01, 0.03), -s * 0.05, 0.26)][int(rng.integers(3))]
        swing_far = swing if com_far[2] != 0.26 or com_far[0] > 0.1 else \
            tf.translation([rng.uniform(0.2, 0.35), -s * 0.1, 0.0])
        wb_far.append((BodyTargets(side, com_far, swing_far), stand))

    rows = [
        ('FK all links/frames + CoM', _stats(fk_com, [(q,) for q in postures])),
        ('leg IK, one leg (6 DoF)', _stats(legs.solve_leg, [(pl, 'left') for pl, _ in pairs])),
        ('leg IK, fixed HipYawPitch (5 DoF)',
         _stats(legs.solve_leg_with_fixed_hyp, [(pr, 'right', -0.1) for _, pr in pairs])),
        ('leg IK, both legs coupled',
         _stats(legs.solve_legs, [(pl, pr, 'left') for pl, pr in pairs])),
        ('walking cycle: (FK+CoM + both legs) x 3',
         _stats(cycle, [(q, pl, pr) for q, (pl, pr) in zip(postures, pairs)])),
        ('arm IK, position (hand point)',
         _stats(lambda p, s: arms.solve_arm(p[:3, 3], s), arm_targets)),
        ('arm IK, position + rotation',
         _stats(lambda p, s: arms.solve_arm(p[:3, 3], s, rotation=p[:3, :3]), arm_targets)),
        ('arm IK, gripper point, position',
         _stats(lambda p, s: arms.solve_arm(p[:3, 3], s, point='gripper'), arm_targets)),
        ('arm IK, unreachable (nearest)', _stats(lambda p, s: arms.solve_arm(p[:3, 3], s), far)),
        ("leg IK unreachable, 'global' (default)", _stats(legs.solve_leg, leg_far)),
        ("leg IK unreachable, 'local'", _stats(legs_local.solve_leg, leg_far)),
        ("leg IK unreachable, 'clamp'", _stats(legs_clamp.solve_leg, leg_far)),
        ('whole-body IK (kinematics node), reachable', _stats(wbik.solve, wb_reach)),
        ('whole-body IK, unreachable (bounded)', _stats(wbik.solve, wb_far)),
    ]
    width = max(len(r[0]) for r in rows)
    print(f'{"per call":<{width}}  {"median [us]":>12}  {"p99 [us]":>10}  {"calls":>6}')
    for name, (med, p99, count) in rows:
        print(f'{name:<{width}}  {med:12.1f}  {p99:10.1f}  {count:6d}')
    cyc = dict((r[0], r[1]) for r in rows)['walking cycle: (FK+CoM + both legs) x 3']
    worst = 0.0
    for args_ in wb_far:
        t0 = time.perf_counter_ns()
        wbik.solve(*args_)
        worst = max(worst, (time.perf_counter_ns() - t0) / 1e3)
    print(f'whole-body IK, worst unreachable call of {len(wb_far)}: {worst:.0f} us '
          f'(DCM cycle 10000 us) [load average {os.getloadavg()[0]:.1f}]')
    verdict = 'OK' if cyc[0] <= 300.0 else 'OVER'
    print(f'walking-cycle target 300 us: median {cyc[0]:.1f} us, p99 {cyc[1]:.1f} us -> {verdict}')
    # what the thesis' simplification (ElbowOffsetY ignored) would cost on the V3.3 arm
    thesis = ArmIk.__new__(ArmIk)
    thesis.geometry = {s: dataclasses.replace(g, elbow_offset_y=0.0)
                       for s, g in arms.geometry.items()}
    errs = []
    for pose, side in arm_targets:
        res = thesis.solve_arm(pose[:3, 3], side)
        errs.append(np.linalg.norm(arms.forward(res.angles, side, 'hand')[:3, 3] - pose[:3, 3]))
    print(f'ElbowOffsetY ignored (thesis): hand error median {1e3 * np.median(errs):.2f} mm, '
          f'max {1e3 * np.max(errs):.2f} mm over {len(errs)} reachable targets '
          f'(this implementation: exact)')


if __name__ == '__main__':
    main()
