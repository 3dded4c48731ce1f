"""One source for every parameter: dataclass defaults come from ``config/*.yaml``.

A parameter class declares its fields with types only; :func:`config_defaults` fills the
defaults from one section of a shipped YAML file when the class is created, so ``LipmParams()``
in a unit test is exactly the shipped configuration. A field without a YAML key, a YAML key
without a field and a default written in the code are all errors (raised at import), so the
code and the files cannot drift apart. :func:`build_params` is the one loader of a mapping
(a config section, tuner overrides, ROS parameters): unknown keys raise, values are coerced to
the declared type.
"""
from __future__ import annotations

import dataclasses
from typing import Any, Callable, Mapping, TypeVar

from nao_walk.description.resources import load_config

T = TypeVar('T')


class ParamsError(ValueError):
    """A parameter mapping does not match its class (unknown or missing key, wrong type)."""


def _section(config: str, section: str | None) -> dict:
    data = load_config(config)
    for part in (section.split('.') if section else []):
        if not isinstance(data, dict) or part not in data:
            raise ParamsError(f'config/{config}.yaml has no section {section!r}')
        data = data[part]
    if not isinstance(data, dict):
        raise ParamsError(f'config/{config}.yaml section {section!r} is not a mapping')
    return data


_COERCE: dict[str, Callable[[Any], Any]] = {'float': float, 'int': int, 'str': str}


def coerce(kind: str, value: Any, where: str) -> Any:
    """``value`` as the annotated type ``kind`` ('float', 'int', 'bool', 'str', or anything else
    unchanged). Booleans must be booleans (YAML ``true``/``false``): ``'no'`` is not silently true."""
    if kind == 'bool':
        if isinstance(value, bool):
            return value
        raise ParamsError(f'{where}: {value!r} is not a bool')
    conv = _COERCE.get(kind)
    if conv is None:
        return value
    if isinstance(value, bool) and kind != 'str':
        raise ParamsError(f'{where}: {value!r} is not a {kind}')
    try:
        return conv(value)
    except (TypeError, ValueError) as exc:
        raise ParamsError(f'{where}: {value!r} is not a {kind}') from exc


def _annotation(cls: type, name: str) -> str:
    for klass in cls.__mro__:
        ann = klass.__dict__.get('__annotations__', {})
        if name in ann:
            a = ann[name]
            return a if isinstance(a, str) else getattr(a, '__name__', str(a))
    return ''


def config_defaults(config: str, section: str | None = None) -> Callable[[type[T]], type[T]]:
    """Class decorator, placed *below* ``@dataclass``: defaults from ``config/<config>.yaml``.

    Every annotated field must have exactly one key in the section and no default in the code.
    """
    def apply(cls: type[T]) -> type[T]:
        where = f'config/{config}.yaml' + (f' [{section}]' if section else '')
        names = [n for n in cls.__dict__.get('__annotations__', {})
                 if not str(cls.__annotations__[n]).startswith('ClassVar')]
        coded = [n for n in names if n in cls.__dict__]
        if coded:
            raise ParamsError(f'{cls.__name__}: defaults belong in {where}, not in the code: {coded}')
        values = _section(config, section)
        missing = [n for n in names if n not in values]
        unknown = sorted(set(values) - set(names))
        if missing or unknown:
            raise ParamsError(f'{cls.__name__} vs {where}: missing {missing}, unknown {unknown}')
        for n in names:
            value = coerce(_annotation(cls, n), values[n], f'{where} {n}')
            if isinstance(value, list):
                value = tuple(value)
            setattr(cls, n, value)
        return cls
    return apply


def build_params(cls: type[T], mapping: Mapping[str, Any] | None, where: str = '') -> T:
    """``cls`` with the keys of ``mapping`` overriding the shipped defaults; unknown keys raise."""
    fields = {f.name for f in dataclasses.fields(cls)}
    mapping = dict(mapping or {})
    unknown = sorted(set(mapping) - fields)
    if unknown:
        raise ParamsError(f'unknown keys in {where or cls.__name__}: {unknown}')
    kwargs = {k: coerce(_annotation(cls, k), v, f'{where or cls.__name__}.{k}')
              for k, v in mapping.items()}
    for k, v in kwargs.items():
        if isinstance(v, list):
            kwargs[k] = tuple(v)
    return cls(**kwargs)
