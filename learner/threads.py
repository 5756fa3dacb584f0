"""The agent's torch work runs on its own number of threads, whoever calls it.

Torch's intra-op thread count is per calling thread (OpenMP); its default is one
thread per core. For networks this small one thread is fastest, and several
threads spin-waiting for a core that another process holds made one update 15x
slower here. ``torch_threads`` sets the count for a block of work and restores the
caller's value afterwards, so neither the caller's settings slow the agent down nor
does the agent change them for good.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch


@contextmanager
def torch_threads(count: int) -> Iterator[None]:
    """Run the block with ``count`` torch intra-op threads in this thread, then restore the previous count."""
    previous = torch.get_num_threads()
    if previous != count:
        torch.set_num_threads(count)
    try:
        yield
    finally:
        if torch.get_num_threads() != previous:
            torch.set_num_threads(previous)
