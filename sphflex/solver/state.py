"""Particle groups: named per-particle arrays that are sorted, compacted and written together."""
from __future__ import annotations

import numpy as np

from .neighbours import permute


class Group:
    """A set of particles (fluid, or boundary) with named arrays of equal length.

    Every array registered with :meth:`add` follows the particles through sorts and exclusions.
    """

    def __init__(self, name: str, n: int, dtype):
        self.name = name
        self.n = int(n)
        self.dtype = np.dtype(dtype)
        self._names = []
        self._scratch = set()
        self._spare = {}
        #: None: every array has exactly ``n`` rows (the default). A number: every array is a
        #: view of the first ``n`` rows of a buffer of ``capacity`` rows, so that particles can be
        #: appended without moving the others (:meth:`append`; inlet/outlet zones).
        self.capacity = None
        self.resizes = 0

    def add(self, name, shape=(), dtype=None, fill=0, values=None, scratch=False):
        """Add an array. ``scratch`` arrays are recomputed from the state before every use
        (accelerations, pressures): they are not carried through sorts."""
        dt = self.dtype if dtype is None else np.dtype(dtype)
        if values is not None:
            arr = np.ascontiguousarray(values, dtype=dt).reshape((self.n,) + tuple(shape))
        else:
            arr = np.full((self.n,) + tuple(shape), fill, dtype=dt)
        if self.capacity is not None:
            v = self._alloc(arr.shape[1:], dt)
            v[...] = arr
            arr = v
        setattr(self, name, arr)
        if scratch:
            self._scratch.add(name)
        elif name not in self._names:
            self._names.append(name)
        return arr

    def has(self, name):
        return name in self._names or name in self._scratch

    @property
    def names(self):
        return tuple(self._names)

    def permute(self, order):
        """Reorder every array by ``order`` (a permutation).

        Arrays of the same shape and dtype share one spare buffer: the first is gathered into
        the spare, the next into the buffer the first left, and so on, so a sort holds one extra
        array per shape (e.g. one ``(n, 3)`` for positions, velocities and their start-of-step
        copies) instead of a spare for every array (by count: 80 B per particle less in a 3-D
        float64 fluid with the Symplectic scheme). Where a scratch array has the class's shape
        and dtype (accelerations for positions, pressures for densities), its buffer is the
        spare and it takes the one left at the end: its values are recomputed before they are
        read anyway, so that class holds no spare at all (measured, docs/performance.md "Memory
        per particle in 3-D"). One parallel gather per array: arrays of a class must be gathered
        one after the other."""
        classes = {}
        for name in self._names:
            a = getattr(self, name)
            classes.setdefault((a.shape, a.dtype.str), []).append(name)
        lenders = {}
        for name in sorted(self._scratch):
            a = getattr(self, name)
            lenders.setdefault((a.shape, a.dtype.str), name)
        spares = {}
        for key, names in classes.items():
            lender = lenders.get(key)
            free = getattr(self, lender) if lender is not None else self._spare.get(key)
            if free is None:
                free = self._alloc(key[0][1:], np.dtype(key[1]))
            if len(order):
                for name in names:
                    a = getattr(self, name)
                    permute(a, order, free)
                    setattr(self, name, free)
                    free = a
            if lender is not None:
                setattr(self, lender, free)
            else:
                spares[key] = free
        self._spare = spares

    def restore(self, arrays: dict, n: int):
        """Replace the carried arrays by ``arrays`` (a checkpoint's), for ``n`` particles."""
        missing = sorted(set(self._names) - set(arrays))
        if missing:
            raise KeyError(f"{self.name}: the checkpoint lacks {missing}")
        if self.capacity is not None:
            self.n = int(n)
            self.capacity = max(self.capacity, self.n)
            for name in self._names:
                a = getattr(self, name)
                v = self._alloc(a.shape[1:], a.dtype)
                v[...] = arrays[name]
                setattr(self, name, v)
            for name in self._scratch:
                a = getattr(self, name)
                setattr(self, name, self._alloc(a.shape[1:], a.dtype))
            self._spare.clear()
            return
        for name in self._names:
            a = getattr(self, name)
            setattr(self, name, np.ascontiguousarray(arrays[name], dtype=a.dtype))
        for name in self._scratch:
            a = getattr(self, name)
            setattr(self, name, np.empty((n,) + a.shape[1:], dtype=a.dtype))
        self._spare.clear()
        self.n = int(n)

    def keep(self, mask):
        """Drop the particles where ``mask`` is False."""
        if self.capacity is not None:
            m = int(mask.sum())
            for name in self._names:
                a = getattr(self, name)
                kept = a[mask]
                v = self._rows(a, m)
                v[...] = kept
                setattr(self, name, v)
            for name in self._scratch:
                setattr(self, name, self._rows(getattr(self, name), m))
            self._spare = {((m,) + k[0][1:], k[1]): self._rows(a, m) for k, a in self._spare.items()}
            self.n = m
            return
        for name in self._names:
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[mask]))
        for name in self._scratch:
            a = getattr(self, name)
            setattr(self, name, np.empty((int(mask.sum()),) + a.shape[1:], dtype=a.dtype))
        self._spare.clear()
        self.n = int(mask.sum())

    # -- a group whose particle count changes (inlet/outlet zones) ------------------------------
    def _alloc(self, rest, dtype):
        """An array of ``n`` rows: with a capacity, the head of a buffer of ``capacity`` rows."""
        if self.capacity is None:
            return np.empty((self.n,) + tuple(rest), dtype=dtype)
        return np.empty((self.capacity,) + tuple(rest), dtype=dtype)[:self.n]

    @staticmethod
    def _rows(a, m):
        """The first ``m`` rows of the buffer ``a`` is a view of."""
        base = a.base if a.base is not None else a
        return base[:m]

    def make_resizable(self, capacity):
        """Hold every array in a buffer of ``capacity`` rows (at least ``n``): :meth:`append`
        then writes new particles after the others, and only a count beyond the capacity moves
        them (into buffers half as large again, counted in ``resizes``). A case without
        inlet/outlet zones never calls this: its arrays are plain."""
        self.capacity = max(int(capacity), self.n)
        for name in self._names + sorted(self._scratch):
            a = getattr(self, name)
            v = self._alloc(a.shape[1:], a.dtype)
            v[...] = a
            setattr(self, name, v)
        self._spare.clear()

    def append(self, src):
        """Append ``len(src)`` particles, each a copy of row ``src[k]`` in every carried array
        (the caller then sets what differs: positions, ids ...). Returns the first new row."""
        k = len(src)
        n0 = self.n
        if self.capacity is None:
            raise RuntimeError(f"{self.name}: append needs make_resizable first")
        src = np.asarray(src, dtype=np.int64)
        if n0 + k > self.capacity:
            cap = int((n0 + k) * 1.5) + 64
            for name in self._names + sorted(self._scratch):
                a = getattr(self, name)
                buf = np.empty((cap,) + a.shape[1:], dtype=a.dtype)
                buf[:n0] = a
                setattr(self, name, buf[:n0])
            self._spare.clear()
            self.capacity = cap
            self.resizes += 1
        m = n0 + k
        for name in self._names:
            a = getattr(self, name)
            v = self._rows(a, m)
            if n0:
                v[n0:] = v[src]
            else:           # nothing to copy: zeros
                v[n0:] = 0
            setattr(self, name, v)
        for name in self._scratch:
            setattr(self, name, self._rows(getattr(self, name), m))
        self._spare = {((m,) + key[0][1:], key[1]): self._rows(a, m) for key, a in self._spare.items()}
        self.n = m
        return n0
