"""An assignment method for Polyform, registered as ``far-first`` (see pyproject.toml).

A method takes the cost matrix (followers x vertices: ``cost[i, g]`` is follower i+1's
distance to vertex g) and returns each follower's vertex index.
"""

from __future__ import annotations

import numpy as np


def far_first(cost: np.ndarray) -> list[int]:
    """The follower whose nearest free vertex is farthest picks first, and takes it.

    A greedy guard against the longest trip (the minimum-time objective's concern) in
    O(n^3), against the n! of Heap's search.
    """
    n = cost.shape[0]
    goal_of = [-1] * n
    free = list(range(cost.shape[1]))
    todo = list(range(n))
    while todo:
        nearest = {i: min(free, key=lambda g: (cost[i, g], g)) for i in todo}
        i = max(todo, key=lambda i: (cost[i, nearest[i]], -i))
        goal_of[i] = nearest[i]
        free.remove(nearest[i])
        todo.remove(i)
    return goal_of
