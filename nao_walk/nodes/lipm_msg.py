"""Pendulum model output ↔ /walk/lipm and gait command ↔ /walk/gait_command
(both std_msgs/Float64MultiArray).

The layouts (names, units, indices) are ``nao_walk.interfaces.topics.LIPM_FIELDS`` and
``GAIT_COMMAND_FIELDS``; this module packs :class:`nao_walk.lipm.pendulum_model.PendulumOutput` and
:class:`nao_walk.lipm.pendulum_model.GaitCommand` into those lists and back. Float64MultiArray
has no header, so the stamp of the sensor cycle travels as ``stamp_sec``/``stamp_nanosec``
(integers, exact in float64). Booleans travel in ``flags`` (:data:`FLAG_BITS`).
"""
from __future__ import annotations

import math

from nao_walk.interfaces import topics as wt
from nao_walk.lipm.phase import ComState, Side, Status, Step
from nao_walk.lipm.pendulum_model import GaitCommand, GaitMode, PendulumOutput
from nao_walk.lipm.phase import StepCommand

FLAG_BITS = {'active': 1, 'switched': 2, 'final_phase': 4, 'stood': 8, 'closed_loop': 16}


class LipmMessageError(ValueError):
    """A /walk/lipm array that does not follow the layout."""


def pack(out: PendulumOutput, stamp_ns: int) -> list[float]:
    """Values in the order of ``LIPM_FIELDS``."""
    flags = sum(bit for name, bit in FLAG_BITS.items() if getattr(out, name))
    last = out.last_step if out.last_step is not None else Step(0.0, 0.0, 0.0)
    p, m, n = out.prediction, out.measured, out.model_now
    values = {
        't': out.phase_time, 't_b': out.t_b, 't_e': out.t_e,
        'origin_x': out.origin[0], 'origin_y': out.origin[1],
        's_x': out.step.x, 's_y': out.step.y, 's_theta': out.step.theta,
        'predicted_vx': n.vx, 'predicted_vy': n.vy, 'com_target_x': p.x, 'com_target_y': p.y,
        'support': int(out.side), 'target_vx': p.vx, 'target_vy': p.vy,
        'measured_x': m.x, 'measured_y': m.y, 'measured_vx': m.vx, 'measured_vy': m.vy,
        'elapsed': out.elapsed_s, 'flags': flags,
        'last_s_x': last.x, 'last_s_y': last.y, 'last_s_theta': last.theta,
        'status': int(out.status), 'model_x': n.x, 'model_y': n.y,
        'stamp_sec': stamp_ns // 1_000_000_000, 'stamp_nanosec': stamp_ns % 1_000_000_000,
    }
    return [float(values[name]) for name in wt.LIPM_FIELDS]


def unpack(data) -> tuple[PendulumOutput, int]:
    """(output, stamp [ns]) from the values of a /walk/lipm message."""
    if len(data) != wt.LIPM_SIZE:
        raise LipmMessageError(f'{len(data)} values (expected {wt.LIPM_SIZE})')
    v = {name: float(data[i]) for i, name in enumerate(wt.LIPM_FIELDS)}
    if not all(math.isfinite(x) for x in v.values()):
        raise LipmMessageError('non-finite values')
    if v['support'] not in (1.0, -1.0):
        raise LipmMessageError(f"support {v['support']} is neither +1 nor -1")
    flags = int(v['flags'])
    has = {name: bool(flags & bit) for name, bit in FLAG_BITS.items()}
    stamp_ns = int(v['stamp_sec']) * 1_000_000_000 + int(v['stamp_nanosec'])
    out = PendulumOutput(
        t=stamp_ns * 1e-9, side=Side(int(v['support'])), active=has['active'],
        phase_time=v['t'], t_b=v['t_b'], t_e=v['t_e'], step=Step(v['s_x'], v['s_y'], v['s_theta']),
        origin=(v['origin_x'], v['origin_y']), status=Status(int(v['status'])),
        prediction=ComState(v['com_target_x'], v['com_target_y'], v['target_vx'], v['target_vy']),
        model_now=ComState(v['model_x'], v['model_y'], v['predicted_vx'], v['predicted_vy']),
        measured=ComState(v['measured_x'], v['measured_y'], v['measured_vx'], v['measured_vy']),
        elapsed_s=v['elapsed'], closed_loop=has['closed_loop'], switched=has['switched'],
        last_step=Step(v['last_s_x'], v['last_s_y'], v['last_s_theta']) if has['switched'] else None,
        final_phase=has['final_phase'], stood=has['stood'])
    return out, stamp_ns


def pack_command(cmd: GaitCommand) -> list[float]:
    """Values in the order of ``GAIT_COMMAND_FIELDS``."""
    c, o = cmd.command, cmd.other_sole
    return [float(v) for v in (int(cmd.mode), c.vx, c.vy, c.wz, int(cmd.support), o.x, o.y,
                               o.theta, 1.0 if cmd.final_allowed else 0.0,
                               cmd.stamp_ns // 1_000_000_000, cmd.stamp_ns % 1_000_000_000)]


def unpack_command(data) -> GaitCommand:
    if len(data) != wt.GAIT_COMMAND_SIZE:
        raise LipmMessageError(f'gait command with {len(data)} values '
                               f'(expected {wt.GAIT_COMMAND_SIZE})')
    v = [float(x) for x in data]
    if not all(math.isfinite(x) for x in v):
        raise LipmMessageError('non-finite gait command')
    if v[0] not in (0.0, 1.0, 2.0) or v[4] not in (1.0, -1.0):
        raise LipmMessageError(f'gait command mode {v[0]} / support {v[4]} out of range')
    return GaitCommand(mode=GaitMode(int(v[0])), command=StepCommand(v[1], v[2], v[3]),
                       support=Side(int(v[4])), other_sole=Step(v[5], v[6], v[7]),
                       final_allowed=v[8] != 0.0,
                       stamp_ns=int(v[9]) * 1_000_000_000 + int(v[10]))
