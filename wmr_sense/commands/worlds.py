"""``wmr-sense worlds``: list the shipped worlds."""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("worlds", help="list the shipped worlds")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..config import load_yaml
    from ..errors import WmrSenseError
    from ..world import list_worlds, resolve_world
    from ..world.world import WORLDS_DIR

    names = list_worlds()
    if not names:     # an installation without its data: say so instead of printing nothing
        raise WmrSenseError(f"no worlds found in {WORLDS_DIR} (the package's data is missing: reinstall wmr-sense)")
    for name in names:
        data = load_yaml(resolve_world(name))
        print(f"{name:12s} {data.get('description', '')}".rstrip())
    return 0
