#!/usr/bin/env python3
"""Node restarts mid-walk: how long until the graph walks again, per node.

    .venv/bin/python bench/restarts.py [--nodes state_estimator walking_engine ...] [--down-s 1]

Brings up the walking graph once (sim_bridge in lockstep and the four controller nodes as
processes, fresh ROS_DOMAIN_ID, localhost discovery; the graph tests' ``WalkingGraph``), walks at
0.1 m/s, then for each node in turn: SIGKILL (a crash), ``--down-s`` wall seconds down, started
again by hand with the README's arguments. It then watches /walk/gait_state: if the engine walks
again on its own the case is "own"; if it stands for 1 s of sim time, the bench calls
/walk/start once (the README's fault table: stands safely, walks on the next command) and the
case is "after /walk/start". The time to walking again is counted from the restart: in wall
seconds (what a user waits, start-up of the Python process included) and in sim seconds. A fall
(ground truth) anywhere between the kill and walking again is reported. Prints a table.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))
from walking_graph import WalkingGraph  # noqa: E402  (the graph tests' harness)

NODES = ('state_estimator', 'walking_engine', 'kinematics', 'lipm_model', 'sim_bridge')
RESTART_ARGS = {'sim_bridge': ('startup_wait_s:=10.0', 'lockstep_timeout_s:=1.5')}
WALKING_FOR = 100          # gait_state messages (1 s of cycles) in a row that count as walking


def ensure_walking(g: WalkingGraph) -> None:
    if g.gait and g.gait[-1][1] == 'walking':
        return
    if g.gait and g.gait[-1][1] == 'fallen':
        assert g.recover(), g.tails()
    res = g.call('/walk/start')
    assert res is not None and res.success, res
    g.cmd_vel(0.1)
    assert g.spin_until(lambda: g.gait[-1][1] == 'walking', 60.0), g.tails()
    assert g.spin_sim(2.0), g.tails()


def restart_case(g: WalkingGraph, name: str, down_s: float, timeout_s: float = 180.0) -> dict:
    ensure_walking(g)
    fallen_before = len(g.fallen)
    g.kill(name)
    g.spin_until(lambda: False, down_s)
    i_gait, i_clock = len(g.gait), len(g.clock)
    wall0 = time.monotonic()
    g.start(name, *RESTART_ARGS.get(name, ('use_sim_time:=true',)))
    sim0: int | None = None if name == 'sim_bridge' else g.now_ns()
    mode, start_called, stand_since = 'own', False, None

    def new_states() -> list[str]:
        return [s for _, s in g.gait[i_gait:]]

    deadline = wall0 + timeout_s
    result = {'node': name, 'mode': 'not walking again', 'wall_s': float('nan'),
              'sim_s': float('nan')}
    while time.monotonic() < deadline:
        g.ex.spin_once(timeout_sec=0.01)
        if name == 'sim_bridge' and sim0 is None and len(g.clock) > i_clock and g.clock[-1] < int(1e9):
            sim0 = 0                     # the new bridge's clock starts at 0 again
        if not g.alive(name):
            result['mode'] = 'exited'
            break
        states = new_states()
        if len(states) >= WALKING_FOR and all(s == 'walking' for s in states[-WALKING_FOR:]):
            result.update(mode=mode, wall_s=time.monotonic() - wall0,
                          sim_s=(g.now_ns() - (sim0 or 0)) * 1e-9 - WALKING_FOR * 0.01)
            break
        if states and states[-1] == 'stand':
            stand_since = stand_since if stand_since is not None else g.now_ns()
            if not start_called and g.now_ns() - stand_since > int(1e9):
                res = g.call('/walk/start')
                g.cmd_vel(0.1)
                start_called, mode = True, 'after /walk/start'
                if res is None or not res.success:
                    result['mode'] = f'/walk/start refused: {res}'
                    break
        else:
            stand_since = None
    result['fell'] = any(f for _, f in g.fallen[fallen_before:])
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--nodes', nargs='+', default=list(NODES), choices=NODES)
    ap.add_argument('--down-s', type=float, default=1.0, help='wall seconds a node stays down')
    args = ap.parse_args()
    os.environ.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    tmp = Path(tempfile.mkdtemp(prefix='restarts_'))
    print(f'restarts: machine {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; logs in {tmp}',
          flush=True)
    g = WalkingGraph(tmp)
    rows = []
    try:
        g.bring_up(90.0, 'lockstep_timeout_s:=1.5')
        for name in args.nodes:
            row = restart_case(g, name, args.down_s)
            rows.append(row)
            print(f'{name}: {row}', flush=True)
    finally:
        g.close()
    print(f'\nload after {os.getloadavg()[0]:.1f}')
    print('| node | walks again | wall s after restart | sim s after restart | fell |')
    print('|---|---|---|---|---|')
    for r in rows:
        print(f"| {r['node']} | {r['mode']} | {r['wall_s']:.1f} | {r['sim_s']:.1f} | "
              f"{'yes' if r['fell'] else 'no'} |")


if __name__ == '__main__':
    main()
