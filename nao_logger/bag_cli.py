"""``nao_bag``: info | export | plot | replay | analyze | repair | merge for bags written by ``nao_logger``.

Examples::

    nao_bag info bags/nao_20261213T140720_123Z
    nao_bag export BAG /imu.angular_velocity /joint_states.position[LKneePitch] -o imu.csv      # ';' CSV
    nao_bag export BAG '/joint_states.position[*]' --rate 100 --pandas -o joints.csv           # ',' CSV
    nao_bag plot BAG --panel /imu.angular_velocity --panel '/joint_states.position[LKneePitch]' -o imu.png
    nao_bag replay BAG --rate 0.5 --topics '/joint_states,/imu' --loop
    nao_bag analyze BAG -o analysis/
    nao_bag repair BAG
    nao_bag merge BAG -o BAG_single         # one MCAP file (PlotJuggler opens single files)

Exit codes: 0 ok, 2 bad input (unknown topic/field, corrupt or missing bag), 130 interrupted.
"""
from __future__ import annotations

import argparse
import sys

from nao_logger.selection import split_patterns


def _cmd_info(a) -> int:
    from nao_logger.bag_info import bag_info, format_info
    print(format_info(bag_info(a.bag, a.gap_factor)))
    return 0


def _cmd_export(a) -> int:
    from nao_logger.bag_read import read_series
    from nao_logger.export import export_csv
    series = read_series(a.bag, a.fields, header_stamp=a.header_stamp)
    out = a.output if a.output != '-' else sys.stdout
    n = export_csv(series, out, rate_hz=a.rate, absolute=a.absolute, pandas=a.pandas)
    if a.output != '-':
        print(f'{a.output}: {n} rows x {len(series) + 1} columns', file=sys.stderr)
    return 0


def _cmd_plot(a) -> int:
    from nao_logger.bag_read import read_series
    from nao_logger.plot import plot_panels
    specs = [split_patterns(p) for p in (a.panel or [])] + [[f] for f in a.fields]
    if not specs:
        raise ValueError('give fields (positional) or --panel "f1,f2"')
    flat = [f for spec in specs for f in spec]
    series = read_series(a.bag, flat, header_stamp=a.header_stamp)
    panels = []
    for spec in specs:
        from nao_logger.fields import parse
        prefixes = [parse(f).text for f in spec]
        panels.append([s for s in series if any(s.name == p or s.name.startswith(p + '.') or
                                                 s.name.startswith(p + '[') or p.endswith('[*]') and
                                                 s.name.startswith(p[:-3] + '[') for p in prefixes)])
    out = plot_panels(panels, a.output, title=a.title or str(a.bag), show=a.show)
    if out:
        print(out)
    return 0


def _cmd_replay(a) -> int:
    import rclpy
    from nao_logger.replay import bag_items, replay
    bag_items(a.bag, split_patterns(a.topics) or None, skip_clock=a.clock_hz > 0)   # bad input: fail before init
    from nao_walk.interfaces.discovery import default_to_localhost
    default_to_localhost()
    rclpy.init(args=a.ros_args)
    try:
        n = replay(a.bag, rate=a.rate, topics=split_patterns(a.topics) or None, loop=a.loop,
                   clock_hz=a.clock_hz, wait_for_subscribers_s=a.wait_for_subscribers)
        print(f'replayed {n} messages', file=sys.stderr)
    except KeyboardInterrupt:
        return 130
    finally:
        if rclpy.ok():
            rclpy.shutdown()
    return 0


def _cmd_analyze(a) -> int:
    from nao_logger.analyze_bag import analyze, format_summary
    summary = analyze(a.bag, a.output, push_threshold_n=a.push_threshold, before_s=a.before, after_s=a.after,
                      t0_s=a.t0)
    print(format_summary(summary))
    return 0


def _cmd_repair(a) -> int:
    from nao_logger.repair import repair
    r = repair(a.bag, dry_run=a.dry_run)
    print(f'{r.bag}: {len(r.files)} files, {r.messages} messages'
          + ''.join(f'; {name}: truncated, salvaged {n} messages' for name, n in r.salvaged.items())
          + (f'; corrupt: {r.corrupt}' if r.corrupt else '')
          + (' (dry run)' if a.dry_run else ''))
    return 0


def _cmd_merge(a) -> int:
    from nao_logger.merge import merge
    out, n = merge(a.bag, a.output)
    print(f'{out}: {n} messages in one MCAP file')
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='nao_bag', description=__doc__.split('\n')[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    sub = p.add_subparsers(dest='cmd', required=True)
    s = sub.add_parser('info', help='topics, types, counts, rates, gaps, duration')
    s.add_argument('bag')
    s.add_argument('--gap-factor', type=float, default=1.5, help='gap = interval > factor x median')
    s.set_defaults(func=_cmd_info)
    s = sub.add_parser('export', help="fields to CSV (';' + header row; --pandas: ',')")
    s.add_argument('bag')
    s.add_argument('fields', nargs='+', help="field paths, e.g. /imu.angular_velocity.x '/joint_states.position[*]'")
    s.add_argument('-o', '--output', default='-', help='CSV file (default stdout)')
    s.add_argument('--rate', type=float, default=None, help='resample on a uniform grid [Hz]')
    s.add_argument('--absolute', action='store_true', help='t_s = absolute bag time (default: from first row)')
    s.add_argument('--pandas', action='store_true', help="',' separator (pandas.read_csv default)")
    s.add_argument('--header-stamp', action='store_true', help='time from header.stamp instead of bag time')
    s.set_defaults(func=_cmd_export)
    s = sub.add_parser('plot', help='fields over time to PNG (panels share the time axis)')
    s.add_argument('bag')
    s.add_argument('fields', nargs='*', help='one panel per field')
    s.add_argument('--panel', action='append', help="comma-separated fields in one panel (repeatable)")
    s.add_argument('-o', '--output', default='plot.png')
    s.add_argument('--title', default='')
    s.add_argument('--show', action='store_true', help='interactive window (zoom, value read-out) if a display exists')
    s.add_argument('--header-stamp', action='store_true')
    s.set_defaults(func=_cmd_plot)
    s = sub.add_parser('replay', help='republish raw CDR with /clock from bag time')
    s.add_argument('bag')
    s.add_argument('--rate', type=float, default=1.0, help='speed factor (2 = twice as fast)')
    s.add_argument('--topics', default=None, help='comma-separated globs')
    s.add_argument('--loop', action='store_true')
    s.add_argument('--clock-hz', type=float, default=100.0, help='generated /clock rate; 0 = replay recorded /clock')
    s.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='S',
                   help='wait up to S seconds until every topic has a subscriber')
    s.add_argument('--ros-args', dest='ros_args', nargs=argparse.REMAINDER, default=None)
    s.set_defaults(func=_cmd_replay)
    s = sub.add_parser('analyze', help="the thesis' walking figures (8.4, 8.6, 8.8, 8.10) + summary")
    s.add_argument('bag')
    s.add_argument('-o', '--output', default='analysis')
    s.add_argument('--push-threshold', type=float, default=1.0, help='|F| above which a push is counted [N]')
    s.add_argument('--before', type=float, default=2.0, help='window before a push [s]')
    s.add_argument('--after', type=float, default=4.0, help='window after a push [s]')
    s.add_argument('--t0', type=float, default=None,
                   help='scenario start in bag time [s] (default: the run directory\'s summary.json, else first /cmd_vel)')
    s.set_defaults(func=_cmd_analyze)
    s = sub.add_parser('repair', help='reindex: salvage truncated MCAP files, rebuild summaries and metadata.yaml')
    s.add_argument('bag')
    s.add_argument('--dry-run', action='store_true')
    s.set_defaults(func=_cmd_repair)
    s = sub.add_parser('merge', help='copy into a bag with a single MCAP file')
    s.add_argument('bag')
    s.add_argument('-o', '--output', default=None, help='new bag directory (default <bag>_merged)')
    s.set_defaults(func=_cmd_merge)
    return p


def main(args=None) -> int:
    from nao_logger.analyze_bag import AnalyzeError
    from nao_logger.bag_read import BagError
    from nao_logger.export import ExportError
    from nao_logger.fields import FieldError
    from nao_logger.merge import MergeError
    from nao_logger.plot import PlotError
    from nao_logger.repair import RepairError
    from nao_logger.replay import ReplayError
    from nao_logger.selection import SelectionError
    a = build_parser().parse_args(args)
    if a.cmd == 'replay' and a.ros_args is not None:
        a.ros_args = ['--ros-args', *a.ros_args]
    try:
        return a.func(a)
    except (BagError, FieldError, SelectionError, ExportError, PlotError, RepairError, ReplayError,
            AnalyzeError, MergeError, ValueError, FileNotFoundError) as err:
        print(f'nao_bag {a.cmd}: error: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:          # `nao_bag info BAG | head`
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == '__main__':
    sys.exit(main())
