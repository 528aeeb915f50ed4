"""What the machine was doing during a benchmark: the hypervisor's steal share and the load.

On a virtual machine two busy vCPUs may get less than two cores: ``steal`` is the share of the
machine's CPU time the hypervisor gave to other machines.  Every benchmark prints it with its
figures, so that a slow figure on a busy host is recognized as such.
"""
from __future__ import annotations

import os


def cpu_ticks() -> list[int]:
    """The machine's CPU time counters (Linux /proc/stat: user nice system idle iowait irq
    softirq steal), or [] elsewhere."""
    try:
        with open("/proc/stat") as f:
            return [int(x) for x in f.readline().split()[1:9]]
    except OSError:
        return []


def steal_share(before: list[int], after: list[int]) -> float:
    """Share of the machine's CPU time the hypervisor gave to others (steal) in between."""
    if not before or not after:
        return float("nan")
    d = [a - b for a, b in zip(after, before)]
    return d[7] / max(1, sum(d))


class Watch:
    """``with Watch() as w: ...`` then ``w.steal`` (share) and ``w.load`` (mean 1-min load)."""

    def __enter__(self) -> "Watch":
        self._ticks, self._load = cpu_ticks(), os.getloadavg()[0]
        return self

    def __exit__(self, *exc) -> None:
        self.steal = steal_share(self._ticks, cpu_ticks())
        self.load = (self._load + os.getloadavg()[0]) / 2

    def __str__(self) -> str:
        return f"steal {100 * self.steal:.1f} %, load {self.load:.1f} on {os.cpu_count()} cores"
