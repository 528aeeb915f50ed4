"""``wmr-sense worlds``: list the shipped worlds."""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("worlds", help="list the shipped worlds")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..config import load_yaml
    from ..world import list_worlds, resolve_world

    for name in list_worlds():
        data = load_yaml(resolve_world(name))
        print(f"{name:12s} {data.get('description', '')}".rstrip())
    return 0
