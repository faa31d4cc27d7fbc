"""A compiled binary min-heap of (key, id) pairs in two arrays, for the descent, the grid's
shortest path and the VG's A*.

Ties on the key pop the smaller id first, as Python's heapq does with (key, id) tuples, so
a compiled walk pops in the same order as a heapq one. The heap's size lives in count[0].
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def _less(keys, ids, a, b):
    return keys[a] < keys[b] or (keys[a] == keys[b] and ids[a] < ids[b])


@njit(cache=True, nogil=True)
def heap_push(keys, ids, count, key, item):
    """Add (key, item); the arrays must have room for count[0] + 1 entries."""
    k = count[0]
    count[0] = k + 1
    keys[k], ids[k] = key, item
    while k > 0:
        up = (k - 1) >> 1
        if not _less(keys, ids, k, up):
            break
        keys[k], keys[up] = keys[up], keys[k]
        ids[k], ids[up] = ids[up], ids[k]
        k = up


@njit(cache=True, nogil=True)
def heap_pop(keys, ids, count):
    """Remove and return the smallest (key, item); count[0] must be > 0."""
    key, item = keys[0], ids[0]
    n = count[0] - 1
    count[0] = n
    keys[0], ids[0] = keys[n], ids[n]
    k = 0
    while True:
        child = 2 * k + 1
        if child >= n:
            break
        if child + 1 < n and _less(keys, ids, child + 1, child):
            child += 1
        if not _less(keys, ids, child, k):
            break
        keys[k], keys[child] = keys[child], keys[k]
        ids[k], ids[child] = ids[child], ids[k]
        k = child
    return key, item
