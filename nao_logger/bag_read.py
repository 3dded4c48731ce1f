"""Reading our bags: open with clear errors, iterate decoded messages, extract field series.

Times: ``t_ns`` is the bag (log) time: the header stamp where the message has one, else the logger's node
clock at receipt (sim time with use_sim_time); see :mod:`nao_logger.stamps`.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np
from rosbags.highlevel import AnyReader

from nao_logger import fields as F
from nao_logger.selection import TopicSelection


class BagError(RuntimeError):
    """Bag missing, unreadable or corrupt (message says what to do)."""


@contextmanager
def open_bag(path: str | Path) -> Iterator[AnyReader]:
    """AnyReader on a rosbag2 directory; BagError with a hint instead of raw reader exceptions."""
    path = Path(path)
    if not path.exists():
        raise BagError(f'bag {path} does not exist')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        hint = ' (run `nao_bag repair` to rebuild it)' if any(path.glob('*.mcap')) else ''
        raise BagError(f'{path} has no metadata.yaml{hint}')
    reader = AnyReader([path])
    try:
        reader.open()
    except Exception as err:  # noqa: BLE001 - rosbags raises ReaderError/AnyReaderError/struct.error
        raise BagError(f'cannot read bag {path}: {err} (corrupt file? try `nao_bag repair {path}`)') from err
    try:
        yield reader
    finally:
        reader.close()


def topics_of(reader: AnyReader) -> dict[str, str]:
    """topic -> message type."""
    return {c.topic: c.msgtype for c in reader.connections}


def iter_messages(reader: AnyReader, topics: Sequence[str] | None = None):
    """Yield (topic, t_ns, decoded message) in time order; BagError on a corrupt chunk."""
    conns = [c for c in reader.connections if topics is None or c.topic in topics]
    try:
        for conn, t_ns, raw in reader.messages(connections=conns):
            yield conn.topic, t_ns, reader.deserialize(raw, conn.msgtype)
    except (F.FieldError, BagError):
        raise
    except Exception as err:  # noqa: BLE001
        raise BagError(f'corrupt data in bag: {err}') from err


@dataclass
class Series:
    """One signal: times [s] (bag time) and values."""

    name: str
    topic: str
    t_s: np.ndarray
    values: np.ndarray
    msgtype: str = ''
    unit: str | None = None      # set for derived series; else looked up by nao_logger.units


def read_series(path: str | Path, paths: Sequence[str], *, header_stamp: bool = False,
                skip_empty: bool = False) -> list[Series]:
    """Series of the field paths (expanded: ``[*]``, sub-messages, whole topics). FieldError if unknown.

    ``header_stamp``: use ``header.stamp`` of the message as time where it has one (else bag time).
    """
    parsed = [F.parse(p) for p in paths]
    with open_bag(path) as reader:
        available = topics_of(reader)
        for fp in parsed:
            if fp.topic not in available:
                raise F.FieldError(f'unknown topic {fp.topic!r} in {fp.text!r}; bag has: '
                                   + ', '.join(sorted(available)))
        wanted = {fp.topic for fp in parsed}
        leaves: dict[str, list] = {}
        getters: dict[str, list] = {t: [] for t in wanted}
        data: dict[str, list] = {}
        times: dict[str, list] = {t: [] for t in wanted}
        for topic, t_ns, msg in iter_messages(reader, list(wanted)):
            if topic not in leaves:
                leaves[topic] = []
                for fp in parsed:
                    if fp.topic == topic:
                        leaves[topic].extend(F.expand(msg, fp))
                unique = {lf.text: lf for lf in leaves[topic]}
                getters[topic] = [(text, F.getter(lf)) for text, lf in unique.items()]
                for name, _ in getters[topic]:
                    data.setdefault(name, [])
            t = t_ns
            if header_stamp and hasattr(msg, 'header'):
                t = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            times[topic].append(t)
            for name, get in getters[topic]:
                data[name].append(get(msg))
    out = []
    for topic in [fp.topic for fp in parsed]:
        if topic not in leaves:
            if not skip_empty:
                raise F.FieldError(f'topic {topic!r} has no messages in the bag')
            continue
        t = np.asarray(times[topic], dtype=np.int64) / 1e9
        for name, _ in getters[topic]:
            if any(s.name == name for s in out):
                continue
            out.append(Series(name, topic, t, np.asarray(data[name], dtype=float), available[topic]))
    return out


def select_topics(reader: AnyReader, include: Sequence[str] | None, exclude: Sequence[str] | None = None,
                  ) -> list[str]:
    """Topic names of the bag selected by globs; SelectionError if an include pattern matches nothing."""
    sel = TopicSelection.from_lists(include or ['*'], exclude)
    return sel.require(sorted(topics_of(reader)))
