"""Field paths: select numeric signals inside messages (NaoObserve's variable tree, one string per variable).

Syntax: ``<topic>[.<field>|[<index>]]...``; the topic is everything before the first ``.`` (ROS names have
no dots). Examples::

    /imu.angular_velocity.x
    /joint_states.position[LKneePitch]      # index by joint name (sibling 'name' list)
    /fsr.effort[LFsrFL]
    /joint_commands.points[0].positions[LKneePitch]   # name from the enclosing 'joint_names'
    /walk/lipm.position[origin_y]           # a record field (nao_walk.interfaces.records)
    /joint_states.position[*]               # every joint -> one column per name
    /imu.angular_velocity                   # a sub-message -> its numeric leaves (x, y, z)
    /cmd_vel                                # a whole topic -> all numeric leaves (header, covariances skipped)

Name indices are resolved per message (the name order may change); integer indices are positions.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

_NAME_LISTS = ('name', 'names', 'joint_names')
_TOKEN = re.compile(r'\.([A-Za-z_][A-Za-z0-9_]*)|\[([^\]]*)\]')


class FieldError(KeyError):
    """Unknown topic, unknown field, bad index or non-numeric value in a field path."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it readable
        return str(self.args[0]) if self.args else ''


@dataclass(frozen=True)
class FieldPath:
    """A parsed path: topic plus tokens ('attr', name) / ('index', int | str)."""

    topic: str
    tokens: tuple[tuple[str, Any], ...]

    @property
    def text(self) -> str:
        out = self.topic
        for kind, val in self.tokens:
            out += f'.{val}' if kind == 'attr' else f'[{val}]'
        return out


def parse(path: str) -> FieldPath:
    """Parse ``/topic.a.b[i]``; FieldError on bad syntax."""
    path = path.strip()
    if not path.startswith('/'):
        path = '/' + path
    cut = [i for i in (path.find('.'), path.find('[')) if i >= 0]
    cut_at = min(cut) if cut else len(path)
    topic, rest = path[:cut_at], path[cut_at:]
    if not re.fullmatch(r'/[A-Za-z0-9_/~{}]*', topic) or topic == '/':
        raise FieldError(f'bad topic name {topic!r} in field path {path!r}')
    tokens: list[tuple[str, Any]] = []
    pos = 0
    while pos < len(rest):
        m = _TOKEN.match(rest, pos)
        if not m:
            raise FieldError(f'bad field path {path!r} at {rest[pos:]!r} (use .field or [index])')
        if m.group(1) is not None:
            tokens.append(('attr', m.group(1)))
        else:
            idx = m.group(2).strip()
            if not idx:
                raise FieldError(f'empty index [] in {path!r}')
            tokens.append(('index', int(idx) if re.fullmatch(r'-?\d+', idx) else idx))
        pos = m.end()
    return FieldPath(topic, tuple(tokens))


def _fields_of(obj: Any) -> list[str]:
    return [k for k in getattr(obj, '__dataclass_fields__', {}) if not k.startswith('__')]


def _names_for(topic: str, attr: str | None, parents: Sequence[Any]) -> Sequence[str] | None:
    for parent in reversed(parents):
        for key in _NAME_LISTS:
            names = getattr(parent, key, None)
            if isinstance(names, (list, tuple)) and (not names or isinstance(names[0], str)):
                return names
    return None


def _is_leaf(value: Any) -> bool:
    return isinstance(value, (int, float, bool, np.number, np.bool_))


def _is_array(value: Any) -> bool:
    return isinstance(value, (list, tuple, np.ndarray))


def resolve(msg: Any, fp: FieldPath) -> Any:
    """Value at ``fp`` inside one decoded message (rosbags dataclass). FieldError if it does not exist."""
    obj, parents, attr = msg, [], None
    for kind, val in fp.tokens:
        if kind == 'attr':
            if val not in _fields_of(obj):
                raise FieldError(f'{fp.text}: no field {val!r} in {type(obj).__name__}; '
                                 f'fields: {", ".join(_fields_of(obj)) or "none"}')
            parents.append(obj)
            obj, attr = getattr(obj, val), val
            continue
        if not _is_array(obj):
            raise FieldError(f'{fp.text}: [{val}] applied to a non-array ({type(obj).__name__})')
        if isinstance(val, str):
            names = _names_for(fp.topic, attr, parents)
            if names is None:
                raise FieldError(f'{fp.text}: no name list to resolve [{val}] (use an integer index)')
            try:
                i = list(names).index(val)
            except ValueError:
                raise FieldError(f'{fp.text}: name {val!r} not in {list(names)}') from None
        else:
            i = val
        if not -len(obj) <= i < len(obj):
            raise FieldError(f'{fp.text}: index {val} out of range (length {len(obj)})')
        parents.append(obj)
        obj, attr = obj[i], None
    return obj


def expand(msg: Any, fp: FieldPath) -> list[FieldPath]:
    """Leaf paths below ``fp`` (``[*]`` and sub-messages expanded) for one sample message."""
    tokens = list(fp.tokens)
    if ('index', '*') in tokens:
        k = tokens.index(('index', '*'))
        head = FieldPath(fp.topic, tuple(tokens[:k]))
        arr = resolve(msg, head)
        if not _is_array(arr):
            raise FieldError(f'{fp.text}: [*] applied to a non-array')
        parents = [resolve(msg, FieldPath(fp.topic, tuple(tokens[:j]))) for j in range(k)]
        last = tokens[k - 1][1] if k and tokens[k - 1][0] == 'attr' else None
        names = _names_for(fp.topic, last, parents)
        keys = list(names) if names is not None and len(names) == len(arr) else list(range(len(arr)))
        out: list[FieldPath] = []
        for key in keys:
            out.extend(expand(msg, FieldPath(fp.topic, tuple(tokens[:k] + [('index', key)] + tokens[k + 1:]))))
        return out
    value = resolve(msg, fp)
    if _is_leaf(value):
        return [fp]
    if _is_array(value):
        return expand(msg, FieldPath(fp.topic, fp.tokens + (('index', '*'),)))
    if isinstance(value, str):
        raise FieldError(f'{fp.text}: string field is not a numeric signal')
    out = []
    explicit = len(fp.tokens)
    for name in _fields_of(value):
        if explicit == 0 and name == 'header' or 'covariance' in name:
            continue
        sub = getattr(value, name)
        if isinstance(sub, str) or (_is_array(sub) and len(sub) and isinstance(sub[0], str)):
            continue
        if _is_array(sub) and len(sub) and not _is_leaf(sub[0]):
            continue  # arrays of messages (e.g. trajectory points) only on explicit request
        if name == 'layout':
            continue
        out.extend(expand(msg, FieldPath(fp.topic, fp.tokens + (('attr', name),))))
    return out


def getter(fp: FieldPath) -> Callable[[Any], float]:
    """Function message -> float for a leaf path (NaN if a name is missing in that message)."""
    def get(msg: Any) -> float:
        try:
            value = resolve(msg, fp)
        except FieldError:
            return float('nan')
        if not _is_leaf(value):
            raise FieldError(f'{fp.text}: not a numeric leaf ({type(value).__name__})')
        return float(value)
    return get
