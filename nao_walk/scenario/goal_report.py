"""Goal events of a scenario run: arrival figures by ground truth and the plot of planned paths,
odometry and ground truth (no rclpy).

Per goal k sent at scenario time ``t_k`` (frame ``odom`` or ``base_footprint``):

* window: from ``t_k`` to the next goal's time (exclusive) or the end of the run;
* ``reached``: the goal walker reported ``arrived`` in the window; ``time_s`` = that report's
  time - ``t_k`` (None if it never arrived); ``state``: the last goal-walker state in the window;
* the goal relative to the robot at ``t_k``: ``G = O_k^-1 goal`` (``odom`` goals, ``O_k`` the
  /odom pose at ``t_k``) or the goal itself (``base_footprint``);
* ground-truth target ``W_k G`` with ``W_k`` the true torso ground pose at ``t_k``;
  ``position_error_m`` / ``yaw_error_rad``: planar distance / |wrapped yaw difference| of the
  true torso pose at the end of the window from that target;
* ``odometry_position_error_m``: the same for the /odom pose against ``O_k G`` (what the
  follower saw; the difference to the true error is odometry drift).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from nao_walk.planning.pose2d import Pose2D, wrap_angle


@dataclass
class GoalRecord:
    """A goal as it was sent, with the poses at that moment (world and odom, x, y, yaw)."""

    time_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    frame: str
    truth_start: tuple[float, float, float] | None
    odom_start: tuple[float, float, float] | None


def _pose_at(samples: Sequence[Sequence[float]], t_s: float) -> Pose2D | None:
    """Last sample (t, x, y, ..., yaw as the last element) at or before ``t_s``."""
    best = None
    for s in samples:
        if s[0] > t_s + 1e-9:
            break
        best = s
    return None if best is None else Pose2D(best[1], best[2], best[-1])


def relative_goal(g: GoalRecord) -> Pose2D | None:
    """The goal relative to the robot when it was sent (None without an odom pose for an
    ``odom`` goal)."""
    goal = Pose2D(g.x_m, g.y_m, g.yaw_rad)
    if g.frame == 'base_footprint':
        return goal
    if g.odom_start is None:
        return None
    return Pose2D(*g.odom_start).relative(goal)


def goal_results(goals: Sequence[GoalRecord], states: Sequence[tuple[float, str]],
                 torso: Sequence[Sequence[float]], odom: Sequence[Sequence[float]],
                 end_s: float) -> list[dict[str, Any]]:
    """summary.json ``goals`` entries (module docstring); ``torso`` rows (t, x, y, z, yaw),
    ``odom`` rows (t, x, y, yaw), ``states`` (t, goal-walker state)."""
    out = []
    for k, g in enumerate(goals):
        last = k + 1 == len(goals)
        t_end = end_s if last else goals[k + 1].time_s
        # the next goal's first report belongs to the next goal (it can share the cycle)
        window = [(t, s) for t, s in states
                  if g.time_s < t and (t <= t_end + 1e-9 if last else t < t_end - 1e-9)]
        arrived = [t for t, s in window if s == 'arrived']
        row: dict[str, Any] = {'x_m': g.x_m, 'y_m': g.y_m, 'yaw_rad': g.yaw_rad,
                               'frame': g.frame, 'sent_s': round(g.time_s, 3),
                               'reached': bool(arrived),
                               'time_s': round(arrived[0] - g.time_s, 3) if arrived else None,
                               'state': window[-1][1] if window else None,
                               'position_error_m': None, 'yaw_error_rad': None,
                               'odometry_position_error_m': None}
        rel = relative_goal(g)
        truth_end = _pose_at(torso, t_end)
        if rel is not None and g.truth_start is not None and truth_end is not None:
            target = Pose2D(*g.truth_start).compose(rel)
            row['position_error_m'] = round(target.distance(truth_end), 4)
            row['yaw_error_rad'] = round(abs(wrap_angle(target.yaw - truth_end.yaw)), 4)
        odom_end = _pose_at(odom, t_end)
        if rel is not None and g.odom_start is not None and odom_end is not None:
            row['odometry_position_error_m'] = round(
                Pose2D(*g.odom_start).compose(rel).distance(odom_end), 4)
        out.append(row)
    return out


def truth_in_odom(goals: Sequence[GoalRecord],
                  torso: Sequence[Sequence[float]]) -> list[tuple[float, float]]:
    """Ground-truth torso path mapped into ``odom`` so that it coincides with the odometry at
    the first goal with both poses (empty without them)."""
    first = next((g for g in goals if g.truth_start and g.odom_start), None)
    if first is None:
        return []
    # odom <- world = O W^-1 (W^-1 = the world origin seen from W)
    odom_from_world = Pose2D(*first.odom_start).compose(Pose2D(*first.truth_start).relative(Pose2D()))
    pts = []
    for s in torso:
        p = odom_from_world.compose(Pose2D(s[1], s[2], 0.0))
        pts.append((p.x, p.y))
    return pts


def plot_goal_paths(path: Path, goals: Sequence[GoalRecord],
                    plans: Sequence[tuple[float, Sequence[float], Sequence[float]]],
                    odom: Sequence[Sequence[float]], torso: Sequence[Sequence[float]]) -> None:
    """Top view in ``odom``: planned paths (/plan), /odom, ground truth, goal poses."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 6))
    for i, (_, xs, ys) in enumerate(plans):
        ax.plot(xs, ys, '--', color='tab:gray', label='plan' if i == 0 else None)
    if odom:
        ax.plot([s[1] for s in odom], [s[2] for s in odom], '-', color='tab:blue', label='odometry')
    truth = truth_in_odom(goals, torso)
    if truth:
        ax.plot([p[0] for p in truth], [p[1] for p in truth], '-', color='tab:green',
                label='ground truth (aligned at the first goal)')
    for k, g in enumerate(goals):
        rel = relative_goal(g)
        if rel is None or g.odom_start is None:
            continue
        goal = Pose2D(*g.odom_start).compose(rel)
        ax.annotate('', xy=(goal.x + 0.15 * math.cos(goal.yaw), goal.y + 0.15 * math.sin(goal.yaw)),
                    xytext=(goal.x, goal.y), arrowprops={'color': 'tab:red', 'arrowstyle': '->'})
        ax.plot([goal.x], [goal.y], 'o', color='tab:red', label='goals' if k == 0 else None)
        ax.annotate(str(k + 1), (goal.x, goal.y), textcoords='offset points', xytext=(5, 5))
    ax.set_xlabel('x [m] (odom)')
    ax.set_ylabel('y [m] (odom)')
    ax.axis('equal')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
