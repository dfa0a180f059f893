"""Stopping a search from another thread: :class:`CancelToken`.

A token handed to :func:`rmbcore.plan`, :meth:`rmbcore.Planner.plan` or
:func:`rmbcore.plan_many` (``cancel=token``) is read by the search at its
checkpoints, every 1024 expansions (docs/design.md §3, "Status"): once
:meth:`CancelToken.cancel` is called, from any thread, the searches given it
return within that many expansions with status ``"cancelled"`` and no path,
and a batch starts no further query (those it has not run are
``"cancelled"`` too). The search runs with the GIL released, so the thread
that cancels is never kept waiting by it.
"""

from __future__ import annotations

from .. import _core

__all__ = ["CancelToken"]


class CancelToken(_core.CancelToken):
    """A thread-safe cancellation flag for searches: set once, read by every search given it.

    >>> import numpy as np, rmbcore
    >>> token = rmbcore.CancelToken()
    >>> token.cancel()                      # from any thread, before or during the search
    >>> rmbcore.plan(np.zeros((200, 200)), (0, 0), (199, 199), algorithm="astar", cancel=token).status
    'cancelled'
    >>> token.reset(); token.cancelled      # cleared: later searches run to the end
    False

    A token stays set until :meth:`reset`; one token may stop many searches at
    once (every request of a server, a batch and its queries).
    """

    def __repr__(self) -> str:
        return f"CancelToken(cancelled={self.cancelled})"
