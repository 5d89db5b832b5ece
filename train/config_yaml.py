"""Bounded YAML of training configs: reading files and ``key=value`` overrides, writing files.

A config is small: aliases must not expand it (a "billion laughs" file of a few hundred bytes
otherwise reaches gigabytes) and nesting must not exhaust the recursion limit, so every YAML
text goes through ``safe_yaml_load``. Errors are ``ConfigError`` with bounded messages
(``short``, ``clip_text``). ``train.config`` (the schema and its validation) re-exports these.
"""

from __future__ import annotations

import reprlib
from pathlib import Path
from typing import Any

import yaml

MAX_YAML_BYTES = 1 << 20
MAX_YAML_EXPANDED = 200_000   # scalar characters + nodes after expanding every alias
MAX_YAML_DEPTH = 64

_short_repr = reprlib.Repr()
_short_repr.maxstring = 60
_short_repr.maxother = 60
_short_repr.maxlist = _short_repr.maxdict = _short_repr.maxtuple = 6
_short_repr.maxlevel = 3


def short(v: Any) -> str:
    """A bounded repr for error messages (a config value may be huge)."""
    return _short_repr.repr(v)


def clip_text(text: str, limit: int = 400) -> str:
    """``text`` cut to ``limit`` characters (messages of other code may quote a whole value)."""
    return text if len(text) <= limit else text[:limit] + f"... [{len(text) - limit} more characters]"


class ConfigError(ValueError):
    """A bad configuration key or value (reported before training starts)."""


def _yaml_expanded_size(root: yaml.Node) -> int:
    """Size of ``root`` with every alias expanded, computed on the shared node graph (no expansion)."""
    memo: dict[int, int] = {}
    depth_of: dict[int, int] = {id(root): 0}
    order: list[yaml.Node] = []
    stack = [root]
    seen: set[int] = set()
    while stack:  # iterative DFS: a deep file must not hit the recursion limit here
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        order.append(node)
        d = depth_of[id(node)]
        if d > MAX_YAML_DEPTH:
            raise ConfigError(f"YAML nested deeper than {MAX_YAML_DEPTH} levels")
        for child in _children(node):
            depth_of.setdefault(id(child), d + 1)
            if id(child) in seen and id(child) not in memo:
                raise ConfigError("YAML holds a recursive alias")
            stack.append(child)
    for node in reversed(order):
        if isinstance(node, yaml.ScalarNode):
            memo[id(node)] = 1 + len(node.value)
        else:
            memo[id(node)] = 1 + sum(memo.get(id(c), 0) for c in _children(node))
    return memo[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [x for kv in node.value for x in kv]
    return []


def safe_yaml_load(text: str, where: str) -> Any:
    """``yaml.safe_load`` with bounded size, nesting and alias expansion; errors -> ``ConfigError``."""
    if len(text) > MAX_YAML_BYTES:
        raise ConfigError(f"{where}: {len(text)} characters of YAML (limit {MAX_YAML_BYTES})")
    loader = yaml.SafeLoader(text)
    try:
        try:
            node = loader.get_single_node()
        except RecursionError:
            raise ConfigError(f"{where}: YAML nested too deeply") from None
        if node is None:
            return None
        size = _yaml_expanded_size(node)
        if size > MAX_YAML_EXPANDED:
            raise ConfigError(f"{where}: YAML expands to {size} nodes + characters through aliases "
                              f"(limit {MAX_YAML_EXPANDED}); refused")
        return loader.construct_document(node)
    except yaml.YAMLError as e:
        raise ConfigError(f"{where} is not valid YAML: {clip_text(str(e))}") from None
    finally:
        loader.dispose()


def load_yaml(path: str | Path, kind: str = "config file") -> dict[str, Any]:
    """The mapping in the YAML file ``path`` (a training config, sweep or hyperparams file: every
    YAML file the project reads comes through here), bounded in size, depth and alias expansion;
    ``ConfigError`` naming ``kind`` and the path otherwise."""
    p = Path(path)
    if not p.exists():
        raise ConfigError(f"{kind} {path} not found")
    if not p.is_file():
        raise ConfigError(f"{kind} {path} is not a regular file (a folder?)")
    try:
        with open(p, "rb") as f:
            raw = f.read(MAX_YAML_BYTES + 1)
        text = raw.decode("utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{kind} {path} cannot be read: {e}") from None
    data = safe_yaml_load(text, f"{kind} {path}")
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{kind} {path} must hold a mapping of keys, got {type(data).__name__}")
    return data


def parse_override(item: str) -> tuple[list[str], Any]:
    """``key=value`` or ``a.b=value`` (nested); the value is parsed as YAML."""
    if "=" not in item:
        raise ConfigError(f"override {short(item)} must look like key=value")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"override {short(item)} has an empty key")
    value = safe_yaml_load(raw, f"override {short(item)}: value")
    return key.split("."), value


def apply_override(cfg: dict[str, Any], path: list[str], value: Any) -> None:
    node = cfg
    for part in path[:-1]:
        nxt = node.get(part)
        if nxt is None:
            nxt = node[part] = {}
        if not isinstance(nxt, dict):
            raise ConfigError(f"override {'.'.join(path)}: {short(part)} is not a mapping")
        node = nxt
    node[path[-1]] = value


def dump_yaml(data: Any, path: str | Path) -> None:
    from asv_gym.io import atomic_write_text  # here: reading configs must not import the env package

    atomic_write_text(path, yaml.safe_dump(data, sort_keys=False))


__all__ = ["ConfigError", "MAX_YAML_BYTES", "MAX_YAML_EXPANDED", "MAX_YAML_DEPTH", "short", "clip_text",
           "safe_yaml_load", "load_yaml", "parse_override", "apply_override", "dump_yaml"]
