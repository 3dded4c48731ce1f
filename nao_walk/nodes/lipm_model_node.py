"""``lipm_model``: the NAO's 3D-LIPM, updated every cycle from the filtered CoM state.

ROS parameter ``strategy`` (default ``config/strategy.yaml``) selects the walking model of
:mod:`nao_walk.strategies` -- ``lipm`` (below), ``lipm_alternative`` (thesis 8.4 x update),
``preview`` (cart-table ZMP preview control, parameters ``preview.*``/``preview_model.*`` from
``config/preview.yaml``) or ``open_loop`` (no measurement feedback); all publish the same
/walk/lipm.

Runs :class:`nao_walk.lipm.pendulum_model.PendulumModel` once per walk/com_state message
(thesis 8.2: adaptive update eq. 8.16-8.21 and 5.15, support switch at ``t_e`` from eq. 8.7/8.8,
dead-time prediction eq. 8.22) and publishes walk/lipm (:class:`LipmRecord`, stamped with the
sensor cycle it answers, frame = support sole).

Inputs: walk/com_state (nav_msgs/Odometry from ``state_estimator``; frame_id = support sole)
and walk/gait_command (:class:`GaitCommandRecord` from ``walking_engine``: idle / walk / stop,
ramped velocity command, other sole's pose). The command is the engine's answer to the previous
cycle. On sim time (lockstep) a CoM state whose previous cycle's command has not been received
yet is held until it is (:class:`nao_walk.nodes.feedback_hold.FeedbackHold`: no timer, at most
until the next CoM state), so a run does not depend on how DDS orders deliveries on a loaded
machine; on wall time it runs at once with the newest command. A CoM state that ran without the
previous cycle's command is counted in ``stale_commands`` (logged). If no CoM state arrives for
``lipm_model.open_loop_after_s`` while a phase runs, the model runs open loop on the node clock
(100 Hz) and flags its output ``closed_loop = 0``; the engine stops after its
``gait.sensor_timeout_s``.
"""
from __future__ import annotations

from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState

from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.interfaces import topics as wt
from nao_walk.interfaces.records import GaitCommandRecord, LipmRecord, RecordCodec, RecordError
from nao_walk.lipm import ComState, GaitCommand, PendulumOutput, Side
from nao_walk.nodes.record_convert import FRAME_SIDE, gait_command, lipm_record, sole_frame
from nao_walk.description.names import DCM_CYCLE_S
from nao_walk.interfaces.stamps import stamp_to_ns
from nao_walk.nodes.feedback_hold import FeedbackHold
from nao_walk.nodes.input_health import InputHealth, chain_links
from nao_walk.nodes.ros_io import CONTROL_QOS, declare_section, spin_node, walk_config_parameters
from nao_walk.strategies import STRATEGIES, make_walking_model


class LipmModelNode(Node):
    def __init__(self, local_chain: bool = False, **node_kwargs) -> None:
        super().__init__('lipm_model', **node_kwargs)
        refuse_live_changes(self)      # parameters are read at start
        cfg = walk_config_parameters(self, ('lipm', 'lipm_model'))
        self.strategy = self._strategy_parameter()
        self.model = self._make_model(cfg)
        self.command = GaitCommand()
        # sim time means lockstep: hold for the feedback; on wall time never wait for it
        self._hold = FeedbackHold(hold=bool(self.get_parameter('use_sim_time').value))
        self._last_com_ns: int | None = None
        self.open_loop_after_s = cfg.model.open_loop_after_s
        self._lipm = RecordCodec(LipmRecord)
        self._gait = RecordCodec(GaitCommandRecord)
        self.pub_lipm = self.create_publisher(JointState, wt.relative(wt.LIPM), CONTROL_QOS)
        # feedback first: a command and a CoM state ready in the same wait run in this order
        if not local_chain:      # else the walking_controller process hands them over
            self.create_subscription(JointState, wt.relative(wt.GAIT_COMMAND), self.on_command,
                                     CONTROL_QOS)
            self.create_subscription(Odometry, wt.relative(wt.COM_STATE), self.on_com_state,
                                     CONTROL_QOS)
        self.create_timer(DCM_CYCLE_S, self._watchdog)   # node clock: follows /clock on sim time
        self.health = InputHealth(self, extra=lambda: {'stale_commands': str(self.stale_commands)},
                                  chain=() if local_chain else chain_links(self.pub_lipm))

    def _strategy_parameter(self) -> str:
        """ROS parameter ``strategy`` (default ``config/strategy.yaml``); unknown -> lipm."""
        from nao_walk.description.resources import load_config
        name = str(self.declare_parameter('strategy', str(load_config('strategy')['strategy'])).value)
        if name not in STRATEGIES:
            self.get_logger().error(f'unknown strategy {name!r} (one of {", ".join(STRATEGIES)}):'
                                    ' running lipm')
            name = 'lipm'
        self.get_logger().info(f'walking strategy: {name}')
        return name

    def _make_model(self, cfg):
        """The strategy's walking model; the preview's sections of ``config/preview.yaml`` are
        ROS parameters ``preview.<key>`` / ``preview_model.<key>``."""
        if self.strategy != 'preview':
            return make_walking_model(self.strategy, cfg.lipm, cfg.model)
        from nao_walk.description.params import build_params
        from nao_walk.description.resources import load_config
        from nao_walk.preview import PreviewParams
        from nao_walk.strategies.preview_strategy import PreviewModelParams
        raw = load_config('preview')
        servo = {**raw['preview'], 'com_height_m': cfg.lipm.com_height_m}
        servo = build_params(PreviewParams, declare_section(self, 'preview', servo), 'preview')
        model = build_params(PreviewModelParams,
                             declare_section(self, 'preview_model', raw['preview_model']),
                             'preview_model')
        return make_walking_model('preview', cfg.lipm, cfg.model, model, servo)

    @property
    def rejected(self) -> int:
        """Inputs rejected so far (all kinds)."""
        return self.health.rejected.total

    def _reject(self, kind: str, why: str) -> None:
        self.health.reject(kind, f'input: {why}')

    def on_command(self, msg: JointState) -> None:
        try:
            rec, ns, _ = self._gait.from_msg(msg)
            self.command = gait_command(rec, ns)
        except RecordError as exc:
            self._reject('walk_gait_command', f'walk/gait_command: {exc}')
            return
        self._hold.feedback(ns)

    @property
    def stale_commands(self) -> int:
        """CoM states that ran without the previous cycle's command."""
        return self._hold.counts.stale

    def on_com_state(self, msg: Odometry) -> None:
        side = FRAME_SIDE.get(msg.header.frame_id)
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        com = ComState(p.x, p.y, v.x, v.y)
        if side is None or not com.is_plausible():
            self._reject('walk_com_state', f'walk/com_state (frame {msg.header.frame_id!r} or values)')
            return
        ns = stamp_to_ns(msg.header.stamp)
        if self._last_com_ns is not None and ns < self._last_com_ns:
            # the clock went back: sim_bridge was restarted; a phase timed on the old clock is void
            self.get_logger().warning(f'time went back from {self._last_com_ns * 1e-9:.3f} s to '
                                      f'{ns * 1e-9:.3f} s: pendulum model reset')
            self.model.reset(side)
        self._last_com_ns = ns
        self._hold.offer(ns, lambda fresh: self._run_cycle(ns, com, side, fresh))

    def _run_cycle(self, ns: int, com: ComState, side: Side, fresh: bool) -> None:
        if not fresh:
            last = self._hold.feedback_ns
            self.get_logger().warning(
                f'cycle {ns * 1e-9:.3f} s runs with the gait command of '
                f'{"none" if last is None else f"{last * 1e-9:.3f} s"}', throttle_duration_sec=2.0)
        self._run(ns, com, side)

    def _run(self, ns: int, com: ComState | None, side: Side | None) -> None:
        self.publish(self.model.update(ns * 1e-9, com, side, self.command), ns)

    def _watchdog(self) -> None:
        now = self.get_clock().now().nanoseconds
        if self._last_com_ns is None or self.model.phase is None:
            return
        if (now - self._last_com_ns) * 1e-9 <= self.open_loop_after_s:
            return
        self.get_logger().warning(f'no walk/com_state for {(now - self._last_com_ns) * 1e-9:.2f} s:'
                                  ' pendulum model runs open loop', throttle_duration_sec=2.0)
        self._run(now, None, None)

    def publish(self, out: PendulumOutput, ns: int) -> None:
        self.pub_lipm.publish(self._lipm.to_msg(lipm_record(out), ns, sole_frame(out.side)))


def main(args=None) -> int:
    return spin_node(LipmModelNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
