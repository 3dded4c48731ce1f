"""``naoqi_bridge``: a NAO V3.3..V5 (NAOqi DCM, via ``qi``) behind the topics of ``sim_bridge``.

Sensors: every ``poll_period_s`` (wall) one ``ALMemory.getListData`` of the keys in
:data:`nao_sim_bridge.naoqi.protocol.SENSOR_KEYS` (DCM time included), published on /joint_states,
/imu, /fsr stamped with the DCM time of the sample (the robot's clock), /clock with
``publish_clock``. A Python client gets no callback synchronised with the 10 ms DCM cycle, so
the sample rate is what the link gives (measured in bench/bridges.py) and samples are not
aligned with DCM cycles.

Actuators: the DCM itself executes the controller's timed commands. /joint_commands become
``DCM.setAlias`` time-separate on an alias of the message's joints (created once per joint set;
RHipYawPitch dropped: one motor), mode = header.frame_id ('' = ClearAfter), times = stamp +
time_from_start in DCM ms, positions clamped to the URDF limits. Points the link would deliver
too late are shifted as a whole to ``command_lead_s`` after the latest sample (timed commands
are sent ahead; the controller already plans with a dead time). Stiffness: the supervisor's
ramped value (:mod:`nao_sim_bridge.safety`) on the hardness alias, one timed point
``command_lead_s`` ahead whenever it changes (the DCM interpolates: no jumps); /joint_stiffness
sets the supervisor's target. On a hold the position buffers are cleared (ClearAll, no points:
the DCM holds); on a re-arm the measured posture is commanded.

Faults: no NAOqi, a missing DCM/ALMemory service or a failing call end the session with an
error line; with ``reconnect`` the bridge connects again every ``reconnect_period_s`` and exits
with code 1 after ``reconnect_timeout_s``, without it at once. SIGINT/SIGTERM ramp down, exit 0.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.dcm_engine import Channel
from nao_sim_bridge.naoqi import protocol as nq
from nao_sim_bridge.robot_node import (STOP, RobotBridgeNode, RobotSample,
                                       install_signal_handlers)
from nao_sim_bridge.ros_convert import TrajectoryCommand
from nao_sim_bridge.safety import StiffnessSupervisor


class NaoqiLinkError(ConnectionError):
    """NAOqi unreachable, a service missing or a call failed (the text says which)."""


class NaoqiLink:
    """qi session with the DCM and ALMemory proxies."""

    def __init__(self, url: str) -> None:
        self.url = url
        self.session = None
        self.dcm = None
        self.memory = None

    def connect(self) -> None:
        import qi
        session = qi.Session()
        try:
            session.connect(self.url)
        except RuntimeError as exc:
            raise NaoqiLinkError(f'cannot connect to NAOqi at {self.url}: {exc}') from None
        try:
            self.dcm = session.service('DCM')
            self.memory = session.service('ALMemory')
        except RuntimeError as exc:
            session.close()
            raise NaoqiLinkError(f'NAOqi at {self.url}: {str(exc).splitlines()[0]}') from None
        self.session = session

    def call(self, what: str, fn, *args):
        try:
            return fn(*args)
        except RuntimeError as exc:
            raise NaoqiLinkError(f'{what} failed: {str(exc).splitlines()[0]}') from None

    def close(self) -> None:
        if self.session is not None:
            try:
                self.session.close()
            finally:
                self.session = None


class NaoqiBridgeNode(RobotBridgeNode):
    """See module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('naoqi_bridge', 'naoqi', 'nao_naoqi_dcm', **kwargs)
        p = self.params
        self.link = NaoqiLink(str(p['url']))
        self.lead_s = float(p['command_lead_s'])
        self.poll_s = float(p['poll_period_s'])
        self.supervisor: StiffnessSupervisor | None = None
        self.k_target = np.full(len(JOINT_NAMES), self.safety_config.start_stiffness)
        self.latest_s: float | None = None
        self._aliases: dict[tuple[str, ...], str] = {}
        self._sent_k: np.ndarray | None = None
        self.get_logger().info(
            f"naoqi_bridge: {p['url']}, poll {self.poll_s * 1e3:g} ms, command lead "
            f"{self.lead_s * 1e3:g} ms{', DRY RUN' if self.dry_run else ''}")

    # ------------------------------------------------------------------ commands
    def _alias_for(self, names: tuple[str, ...]) -> str:
        alias = self._aliases.get(names)
        if alias is None:
            alias = f'nao_walk_{len(self._aliases)}'
            self.link.call('createAlias', self.link.dcm.createAlias,
                           [alias, [nq.actuator_key(n, Channel.POSITION) for n in names]])
            self._aliases[names] = alias
        return alias

    def handle_command(self, cmd: TrajectoryCommand, channel: Channel) -> None:
        if self.supervisor is None or self.latest_s is None:
            self.reject(f'{channel.value} command ignored: no NAOqi connection')
            return
        self.supervisor.command_seen(self.latest_s)
        if not cmd.times_from_start:
            return
        index = {n: i for i, n in enumerate(cmd.names)}
        unknown = [n for n in cmd.names if n not in JOINT_NAMES]
        if unknown or len(index) != len(cmd.names):
            self.reject(f'{channel.value} command rejected: unknown or repeated joints {unknown}')
            return
        values = np.array(cmd.values, dtype=float)              # (points, joints)
        if values.size == 0 or not np.all(np.isfinite(values[~np.isnan(values)])):
            self.reject(f'{channel.value} command rejected: values must be finite')
            return
        if channel is Channel.STIFFNESS:
            last = values[-1]
            for n, v in zip(cmd.names, last):
                if np.isfinite(v):
                    self.k_target[JOINT_NAMES.index(n)] = min(1.0, max(0.0, float(v)))
            return
        names = tuple(n for n in cmd.names if n in nq.ACTUATED)
        cols = [index[n] for n in names]
        lo = np.array([self.lower[JOINT_NAMES.index(n)] for n in names])
        hi = np.array([self.upper[JOINT_NAMES.index(n)] for n in names])
        vals = values[:, cols]
        if np.isnan(vals).any():
            self.reject('position command rejected: NaN (keep) is not supported by the DCM link')
            return
        vals = np.clip(vals, lo, hi)
        t0 = cmd.stamp_ns * 1e-9 if cmd.stamp_ns else self.latest_s
        times = t0 + np.asarray(cmd.times_from_start, dtype=float)
        shift = max(0.0, self.latest_s + self.lead_s - float(times[0]))
        times_ms = np.round((times + shift) * 1e3).astype(int)
        if self.dry_run:
            return
        alias = self._alias_for(names)
        self.link.call('setAlias', self.link.dcm.setAlias,
                       nq.time_separate(alias, cmd.mode, times_ms.tolist(), vals.T.tolist()))

    # ------------------------------------------------------------------ loop
    def run(self, executor: SingleThreadedExecutor) -> int:
        p = self.params
        lost_since: float | None = None
        while rclpy.ok() and not STOP['requested']:
            try:
                self.link.connect()
                lost_since = None
                self.get_logger().info(f'connected to NAOqi at {self.link.url}')
                if self.serve(executor):
                    return 0
            except NaoqiLinkError as exc:
                self.link.close()
                self.supervisor = None
                now = time.monotonic()
                lost_since = now if lost_since is None else lost_since
                if not p['reconnect'] or now - lost_since > float(p['reconnect_timeout_s']):
                    self.get_logger().fatal(f'{exc}; exiting')
                    return 1
                self.get_logger().error(f'{exc}; retrying', throttle_duration_sec=5.0)
                end = time.monotonic() + float(p['reconnect_period_s'])
                while time.monotonic() < end and not STOP['requested']:
                    executor.spin_once(timeout_sec=0.05)
        return 0

    def _send_stiffness(self, k: np.ndarray, t_s: float) -> None:
        """The supervisor's stiffness as one timed hardness point (only when it changed)."""
        if self._sent_k is not None and np.allclose(k, self._sent_k, atol=1e-4):
            return
        self._sent_k = k.copy()
        if self.dry_run:
            return
        idx = [JOINT_NAMES.index(n) for n in nq.ACTUATED]
        self.link.call('setAlias', self.link.dcm.setAlias, nq.time_separate(
            nq.STIFFNESS_ALIAS, 'ClearAll', [int(round((t_s + self.lead_s) * 1e3))],
            [[float(k[i])] for i in idx]))

    def serve(self, executor: SingleThreadedExecutor) -> bool:
        """One session; True when a stop finished."""
        link = self.link
        self._aliases.clear()
        self._sent_k = None
        link.call('createAlias', link.dcm.createAlias,
                  [nq.STIFFNESS_ALIAS, [nq.actuator_key(n, Channel.STIFFNESS) for n in nq.ACTUATED]])
        self.supervisor = StiffnessSupervisor(self.safety_config, len(JOINT_NAMES), self.cycle_s)
        self.k_target[:] = self.safety_config.start_stiffness
        keys = list(nq.SENSOR_KEYS)
        q_prev = t_prev = None
        state = ''
        next_poll = time.monotonic()
        diag_every = max(1, int(round(1.0 / self.poll_s)))
        while True:
            try:
                sample = nq.decode_sample(link.call('getListData', link.memory.getListData, keys))
            except nq.NaoqiProtocolError as exc:
                raise NaoqiLinkError(f'ALMemory reply: {exc}') from None
            t = float(sample['time_s'])
            if t_prev is not None and t <= t_prev:         # no new DCM cycle yet
                self._pace(executor, next_poll)
                next_poll += self.poll_s
                continue
            q = sample['joint_position']
            dq = np.zeros_like(q) if q_prev is None else (q - q_prev) / (t - t_prev)
            q_prev, t_prev = q, t
            self.latest_s = t
            if STOP['requested']:
                if self.dry_run:
                    return True
                self.supervisor.request_stop(f"{STOP['signal'] or 'stop'} received")
            rs = RobotSample(joint_position=q, joint_velocity=dq,
                             joint_stiffness=sample['joint_stiffness'], gyro=sample['gyro'],
                             accel=sample['accel'], angles=sample['angles'], fsr=sample['fsr'],
                             joint_temperature=sample['joint_temperature'],
                             battery_charge=sample['battery_charge'],
                             battery_current_a=sample['battery_current_a'], charging=False)
            ns = int(round(t * 1e9))
            stamp = self.publish_sample(rs, ns)
            self.wait_for_answer(executor, ns, 0.0)
            out = self.supervisor.update(t, sample['joint_stiffness'], self.k_target,
                                         sample['angles'])
            if out.state != state:
                state = out.state
                if state in ('hold', 'ramp_down', 'off'):
                    self.get_logger().warning(f'safety: {state} ({out.reason})')
                else:
                    self.get_logger().info(f'safety: {state} ({out.reason})')
            if not self.dry_run and (out.hold or out.rearm):
                alias = self._alias_for(nq.ACTUATED)
                if out.hold:
                    link.call('setAlias', link.dcm.setAlias,
                              nq.time_separate(alias, 'ClearAll', [], [[] for _ in nq.ACTUATED]))
                else:
                    qa = [float(np.clip(q[i], self.lower[i], self.upper[i]))
                          for i in (JOINT_NAMES.index(n) for n in nq.ACTUATED)]
                    link.call('setAlias', link.dcm.setAlias, nq.time_separate(
                        alias, 'ClearAll', [int(round((t + self.lead_s) * 1e3))],
                        [[v] for v in qa]))
            self._send_stiffness(out.stiffness, t)
            if self.cycles % diag_every == 0:
                self.publish_diagnostics(stamp, rs, 'connected', out.state, out.reason,
                                         warn=out.state not in ('active', 'ramp_up'))
            if self.supervisor.finished:
                self.get_logger().info('stiffness ramped down to 0, stopping')
                return True
            self._pace(executor, next_poll)
            next_poll += self.poll_s

    def _pace(self, executor: SingleThreadedExecutor, next_poll: float) -> None:
        """Run callbacks until the next poll is due (the link's own pacing: a wall period)."""
        while True:
            remaining = next_poll + self.poll_s - time.monotonic()
            if remaining <= 0:
                return
            executor.spin_once(timeout_sec=remaining)


def main(args: list[str] | None = None) -> int:
    """Console script ``naoqi_bridge``."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    install_signal_handlers()
    try:
        node = NaoqiBridgeNode()
    except (ValueError, KeyError) as exc:
        rclpy.logging.get_logger('naoqi_bridge').fatal(f'bad configuration: {exc}')
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    code = 0
    try:
        code = node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.get_logger().info(f'naoqi_bridge stopped: {node.cycles} samples, '
                               f'{node.rejected} rejected')
        node.link.close()
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    raise SystemExit(main())
