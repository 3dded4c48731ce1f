"""Scenario files of ``nao_scenario``: the YAML format, its parsing and validation, loading by path
or shipped name.

This module is the entry point; the pieces live in
  :mod:`nao_walk.scenario.types`  -- the validated data (CmdVel, Push, Event, Scenario, Timeline),
  :mod:`nao_walk.scenario.launch` -- the node table (DEFAULT_NODES) and the per-process helpers.
Their public names are re-exported here (``from nao_walk.scenario.spec import NodeEntry``).

Plain Python (PyYAML only, no numpy, no rclpy) so every rule is testable without ROS.

Scenario YAML (``config/scenarios/<name>.yaml`` or any path)::

    name: demo                      # default: the file stem
    description: free text
    duration_s: 25.0                # scenario length [sim s] (> 0)
    clock_mode: lockstep            # lockstep (default) | realtime  (bridge parameter clock_mode)
    realtime_factor: 1.0            # realtime mode: sim s per wall s
    sim: {noise_enabled: true, dead_time_s: 0.04}    # sim_bridge parameter overrides (keys of
                                    # config/sim.yaml scalars/lists, type-checked against them)
    params: {walking_engine: {...}} # parameter overrides of other nodes (scalars / lists)
    nodes: [sim_bridge, nao_logger] # subset of DEFAULT_NODES to start (default: all; goal_walker
                                    # only when the timeline has a goal event)
    survive_window_s: 3.0           # a push is survived when not fallen this long after its end
    goal_pose: {x_m: 4.0, y_m: 0.0, yaw_rad: 0.0}   # optional, published once on /goal_pose
    timeline:                       # events at scenario time t_s, any order (t = 0: see runner_node)
      - {t_s: 2.0, cmd_vel: {vx_mps: 0.2, vy_mps: 0.0, wz_radps: 0.0}}   # missing = 0
      - {t_s: 2.0, start: true}     # walk (in place) without a velocity
      - {t_s: 12.0, push: {force_N: 30, duration_s: 0.1, direction: lateral_left, body: base_link}}
      - {t_s: 22.0, stop: true}     # cmd_vel 0, stop and stand
      - {t_s: 15.0, kill: kinematics}   # fault injection: SIGKILL that node (not sim_bridge)
      - {t_s: 3.0, goal: {x_m: 1.5, y_m: 0.5, yaw_rad: 1.57, frame: base_footprint}}
                                    # a PoseStamped on /goal_pose for goal_walker; frame odom
                                    # (default) or base_footprint (relative to the robot then);
                                    # sent when the runner sees its time pass (like kill)

Push direction: a name = where the robot is pushed to, in its heading frame (yaw of the torso at
the push; x forward, y left): ``lateral_left`` +y, ``lateral_right`` -y, ``forward`` +x,
``backward`` -x, ``frontal`` = ``backward`` (a push against the front, thesis Fig. 8.6), or a
3-vector ``[x, y, z]`` (normalised) in the frame ``frame: heading`` (default) or ``world``.
The force [N] acts on ``body`` for ``duration_s`` [s]; impulse = force_N * duration_s [N s].
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Iterable

import yaml

from nao_walk.scenario.node_table import DEFAULT_NODES, DEFAULT_SELECTION, NODE_NAMES, NodeEntry
from nao_walk.scenario.launch import (child_env,
                                      default_runs_dir, node_command, node_parameters,
                                      params_yaml, random_domain_id, run_dir_name, select_nodes,
                                      wall_timeout_s)
from nao_walk.scenario.types import CmdVel, Event, GoalCommand, Push, Scenario, Timeline

__all__ = [
    # scenario_types
    'CmdVel', 'Push', 'Event', 'GoalCommand', 'Scenario', 'Timeline',
    # scenario_launch
    'NodeEntry', 'DEFAULT_NODES', 'NODE_NAMES', 'select_nodes', 'node_parameters', 'params_yaml',
    'node_command', 'random_domain_id', 'child_env', 'wall_timeout_s', 'run_dir_name',
    'default_runs_dir',
    # this module
    'ScenarioError', 'DIRECTIONS', 'CLOCK_MODES', 'TOP_KEYS', 'ACTIONS', 'parse_scenario',
    'scenarios_dir', 'available_scenarios', 'resolve_path', 'load_scenario',
]


class ScenarioError(ValueError):
    """A scenario file or value is invalid (the text names the field)."""


DIRECTIONS: dict[str, tuple[float, float, float]] = {
    'lateral_left': (0.0, 1.0, 0.0),
    'lateral_right': (0.0, -1.0, 0.0),
    'forward': (1.0, 0.0, 0.0),
    'backward': (-1.0, 0.0, 0.0),
    'frontal': (-1.0, 0.0, 0.0),
}
CLOCK_MODES = ('lockstep', 'realtime')
TOP_KEYS = {'name', 'description', 'duration_s', 'clock_mode', 'realtime_factor', 'sim', 'params',
            'nodes', 'survive_window_s', 'goal_pose', 'timeline'}
ACTIONS = ('cmd_vel', 'push', 'stop', 'start', 'kill', 'goal')
GOAL_FRAMES = ('odom', 'base_footprint')


# ------------------------------------------------------------------------------- parsing helpers
def _number(value: Any, where: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f'{where}: expected a number, got {value!r}')
    v = float(value)
    if not math.isfinite(v):
        raise ScenarioError(f'{where}: must be finite, got {value!r}')
    if positive and v <= 0:
        raise ScenarioError(f'{where}: must be > 0, got {value!r}')
    if nonneg and v < 0:
        raise ScenarioError(f'{where}: must be >= 0, got {value!r}')
    return v


def _mapping(value: Any, where: str, allowed: Iterable[str] | None = None) -> dict:
    if not isinstance(value, dict):
        raise ScenarioError(f'{where}: expected a mapping, got {value!r}')
    if allowed is not None:
        unknown = sorted(set(map(str, value)) - set(allowed))
        if unknown:
            raise ScenarioError(f'{where}: unknown key(s) {", ".join(unknown)} '
                                f'(allowed: {", ".join(sorted(allowed))})')
    return value


def _cmd_vel(raw: Any, where: str) -> CmdVel:
    m = _mapping(raw, where, ('vx_mps', 'vy_mps', 'wz_radps'))
    keys = ('vx_mps', 'vy_mps', 'wz_radps')
    return CmdVel(*(_number(m.get(k, 0.0), f'{where}.{k}') for k in keys))


def _push(raw: Any, where: str) -> Push:
    m = _mapping(raw, where, ('force_N', 'duration_s', 'direction', 'frame', 'body'))
    for key in ('force_N', 'duration_s', 'direction'):
        if key not in m:
            raise ScenarioError(f'{where}: missing {key}')
    force = _number(m['force_N'], f'{where}.force_N', positive=True)
    duration = _number(m['duration_s'], f'{where}.duration_s', positive=True)
    frame = m.get('frame', 'heading')
    if frame not in ('heading', 'world'):
        raise ScenarioError(f"{where}.frame: expected 'heading' or 'world', got {frame!r}")
    body = m.get('body', 'base_link')
    if not isinstance(body, str) or not body.strip() or '@' in body:
        raise ScenarioError(f'{where}.body: expected a body name, got {body!r}')
    direction = m['direction']
    if isinstance(direction, str):
        if direction not in DIRECTIONS:
            raise ScenarioError(f'{where}.direction: unknown {direction!r} (expected one of '
                                f'{", ".join(DIRECTIONS)} or a vector [x, y, z])')
        name, vec = direction, DIRECTIONS[direction]
    elif isinstance(direction, (list, tuple)) and len(direction) == 3:
        comps = [_number(v, f'{where}.direction[{i}]') for i, v in enumerate(direction)]
        norm = math.sqrt(sum(c * c for c in comps))
        if norm < 1e-9:
            raise ScenarioError(f'{where}.direction: the vector must not be zero')
        name, vec = 'vector', tuple(c / norm for c in comps)
    else:
        raise ScenarioError(f'{where}.direction: expected a name or [x, y, z], got {direction!r}')
    return Push(force, duration, name, vec, frame, body.strip())


def _goal(raw: Any, where: str) -> GoalCommand:
    m = _mapping(raw, where, ('x_m', 'y_m', 'yaw_rad', 'frame'))
    for key in ('x_m', 'y_m'):
        if key not in m:
            raise ScenarioError(f'{where}: missing {key}')
    frame = m.get('frame', 'odom')
    if frame not in GOAL_FRAMES:
        raise ScenarioError(f'{where}.frame: expected one of {", ".join(GOAL_FRAMES)}, '
                            f'got {frame!r}')
    return GoalCommand(_number(m['x_m'], f'{where}.x_m'), _number(m['y_m'], f'{where}.y_m'),
                       _number(m.get('yaw_rad', 0.0), f'{where}.yaw_rad'), frame)


def _event(raw: Any, index: int, duration_s: float) -> Event:
    where = f'timeline[{index}]'
    m = _mapping(raw, where, ('t_s',) + ACTIONS)
    if 't_s' not in m:
        raise ScenarioError(f'{where}: missing t_s')
    t = _number(m['t_s'], f'{where}.t_s', nonneg=True)
    if t > duration_s:
        raise ScenarioError(f'{where}.t_s = {t} is after the end (duration_s = {duration_s})')
    actions = [a for a in ACTIONS if a in m]
    if len(actions) != 1:
        raise ScenarioError(f'{where}: needs exactly one of {", ".join(ACTIONS)}, got '
                            f'{", ".join(actions) or "none"}')
    kind = actions[0]
    if kind == 'cmd_vel':
        return Event(t, kind, cmd_vel=_cmd_vel(m[kind], f'{where}.cmd_vel'), index=index)
    if kind == 'push':
        return Event(t, kind, push=_push(m[kind], f'{where}.push'), index=index)
    if kind == 'goal':
        return Event(t, kind, goal=_goal(m[kind], f'{where}.goal'), index=index)
    if kind == 'kill':
        if m[kind] not in NODE_NAMES or m[kind] == 'sim_bridge':
            raise ScenarioError(f'{where}.kill: expected a node name other than sim_bridge '
                                f'({", ".join(NODE_NAMES[1:])}), got {m[kind]!r}')
        return Event(t, kind, node=m[kind], index=index)
    if m[kind] is not True:
        raise ScenarioError(f'{where}.{kind}: expected true, got {m[kind]!r}')
    return Event(t, kind, index=index)


def _sim_defaults() -> dict[str, Any]:
    from nao_walk.description.resources import load_config
    return {k: v for k, v in load_config('sim').items() if not isinstance(v, dict)}


def _coerce_like(value: Any, default: Any, where: str) -> Any:
    """Value with the ROS parameter type of ``default`` (int -> float where a float is declared)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ScenarioError(f'{where}: expected true/false, got {value!r}')
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f'{where}: expected an integer, got {value!r}')
        return value
    if isinstance(default, float):
        return _number(value, where)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ScenarioError(f'{where}: expected a string, got {value!r}')
        return value
    if isinstance(default, list):
        if not isinstance(value, list) or len(value) != len(default):
            raise ScenarioError(f'{where}: expected a list of {len(default)} numbers, '
                                f'got {value!r}')
        return [_number(v, f'{where}[{i}]') for i, v in enumerate(value)]
    return value


def _params(raw: Any, where: str) -> dict[str, Any]:
    out = {}
    for key, value in _mapping(raw, where).items():
        ok = isinstance(value, (bool, int, float, str)) or (
            isinstance(value, list) and all(isinstance(v, (bool, int, float, str)) for v in value))
        if not ok:
            raise ScenarioError(f'{where}.{key}: expected a scalar or a list, got {value!r}')
        if isinstance(value, float) and not math.isfinite(value):
            raise ScenarioError(f'{where}.{key}: must be finite')
        out[str(key)] = value
    return out


def parse_scenario(data: Any, default_name: str = 'scenario') -> Scenario:
    """Validate the parsed YAML ``data``; ScenarioError names the first bad field."""
    m = _mapping(data, 'scenario', TOP_KEYS)
    if 'duration_s' not in m:
        raise ScenarioError('scenario: missing duration_s')
    duration = _number(m['duration_s'], 'duration_s', positive=True)
    name = m.get('name', default_name)
    if not isinstance(name, str) or not name or any(c in name for c in '/\\ '):
        raise ScenarioError(f'name: expected a word without spaces or slashes, got {name!r}')
    clock_mode = m.get('clock_mode', 'lockstep')
    if clock_mode not in CLOCK_MODES:
        raise ScenarioError(f'clock_mode: expected one of {", ".join(CLOCK_MODES)}, '
                            f'got {clock_mode!r}')
    rtf = _number(m.get('realtime_factor', 1.0), 'realtime_factor', positive=True)
    timeline = m.get('timeline', [])
    if timeline is None:
        timeline = []
    if not isinstance(timeline, list):
        raise ScenarioError(f'timeline: expected a list of events, got {timeline!r}')
    events = sorted((_event(e, i, duration) for i, e in enumerate(timeline)),
                    key=lambda e: (e.t_s, e.index))
    sim_defaults = _sim_defaults()
    sim = {}
    for key, value in _mapping(m.get('sim', {}) or {}, 'sim', sim_defaults).items():
        sim[key] = _coerce_like(value, sim_defaults[key], f'sim.{key}')
    if 'clock_mode' in sim and 'clock_mode' in m and sim['clock_mode'] != clock_mode:
        raise ScenarioError('sim.clock_mode contradicts clock_mode')
    clock_mode = sim.pop('clock_mode', clock_mode)
    params = {}
    for node, raw in _mapping(m.get('params', {}) or {}, 'params', NODE_NAMES).items():
        params[node] = _params(raw or {}, f'params.{node}')
    has_goal = any(ev.kind == 'goal' for ev in events)
    nodes = m.get('nodes', list(NODE_NAMES if has_goal else DEFAULT_SELECTION))
    if not isinstance(nodes, list) or not all(isinstance(n, str) for n in nodes):
        raise ScenarioError(f'nodes: expected a list of node names, got {nodes!r}')
    unknown = [n for n in nodes if n not in NODE_NAMES]
    if unknown:
        raise ScenarioError(f'nodes: unknown {", ".join(unknown)} (known: {", ".join(NODE_NAMES)})')
    if 'sim_bridge' not in nodes:
        raise ScenarioError('nodes: sim_bridge is required (it is the clock)')
    for ev in events:
        if ev.kind == 'goal' and 'goal_walker' not in nodes:
            raise ScenarioError(f'timeline[{ev.index}].goal: needs goal_walker in nodes')
        if ev.kind == 'kill' and ev.node not in nodes:
            raise ScenarioError(f'timeline[{ev.index}].kill: {ev.node} is not in nodes')
    window = _number(m.get('survive_window_s', 3.0), 'survive_window_s', nonneg=True)
    goal = None
    if m.get('goal_pose') is not None:
        g = _mapping(m['goal_pose'], 'goal_pose', ('x_m', 'y_m', 'yaw_rad'))
        goal = tuple(_number(g.get(k, 0.0), f'goal_pose.{k}') for k in ('x_m', 'y_m', 'yaw_rad'))
    desc = m.get('description', '')
    return Scenario(name=name, duration_s=duration, events=tuple(events),
                    description=str(desc) if desc is not None else '', clock_mode=clock_mode,
                    realtime_factor=rtf, sim=sim, params=params,
                    nodes=tuple(n for n in NODE_NAMES if n in nodes), survive_window_s=window,
                    goal_pose=goal)


def scenarios_dir() -> Path:
    """``config/scenarios`` of the package's runtime files."""
    from nao_walk.description.resources import share_root
    return share_root() / 'config' / 'scenarios'


def available_scenarios() -> list[str]:
    """Names of the shipped scenarios."""
    try:
        return sorted(p.stem for p in scenarios_dir().glob('*.yaml'))
    except FileNotFoundError:
        return []


def resolve_path(arg: str) -> Path:
    """A file path, or the name of a shipped scenario (with or without ``.yaml``)."""
    path = Path(arg)
    if path.is_file():
        return path
    stem = arg[:-5] if arg.endswith('.yaml') else arg
    if '/' not in stem:
        candidate = scenarios_dir() / f'{stem}.yaml'
        if candidate.is_file():
            return candidate
    raise ScenarioError(f'scenario {arg!r} is neither a file nor a shipped scenario '
                        f'(shipped: {", ".join(available_scenarios()) or "none"})')


def load_scenario(arg: str) -> Scenario:
    """Read, parse and validate a scenario file or shipped name."""
    path = resolve_path(arg)
    try:
        data = yaml.safe_load(path.read_text(encoding='utf-8'))
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{path}: not valid YAML: {exc}') from None
    try:
        return parse_scenario(data, default_name=path.stem)
    except ScenarioError as exc:
        raise ScenarioError(f'{path}: {exc}') from None
