"""Particles of a 2-D run as filled squares of their true size on a pixel grid.

A 2-D case lies in the x-z plane. Each particle is drawn as a square of side ``dp`` (the
particle spacing) centred on its position, so a lattice of fluid fills its area without gaps or
overlaps. The world -> pixel map is fixed for a whole run (:func:`fit`): ``ppm`` pixels per
metre, the same on both axes.

Pixel convention (box-local, rows counted from the top of the box)::

    col = (x - x0) * ppm            row = height - (z - z0) * ppm

Pixel ``(i, j)`` covers ``col`` in [i, i + 1) and ``row`` in [j, j + 1); a particle covers
every pixel its square touches (so a square is drawn at most one pixel wider than its true size,
and a lattice of fluid shows no moire gaps where the pixel grid and the particle grid beat), and
always the pixel that holds its centre ``(floor(col), floor(row))``. Inside one group, where
squares overlap, either particle may win; the groups are drawn one after the other, so a later
group is on top.
"""
from __future__ import annotations

import math

import numpy as np


def fit(extent, width, height):
    """The largest ``ppm`` (pixels per metre) that fits the world box ``extent`` = (xmin, xmax,
    zmin, zmax) into ``width`` x ``height`` pixels with the aspect ratio kept, and the box's size
    in whole pixels ``(ppm, w, h)`` (w <= width, h <= height)."""
    xmin, xmax, zmin, zmax = extent
    ppm = min(width / (xmax - xmin), height / (zmax - zmin))
    w = min(width, max(1, math.ceil((xmax - xmin) * ppm - 1e-9)))
    h = min(height, max(1, math.ceil((zmax - zmin) * ppm - 1e-9)))
    return ppm, w, h


def pack(rgb):
    """``(..., 3)`` uint8 colours -> ``(...)`` uint32, the byte order of an RGBA image."""
    rgb = np.asarray(rgb, dtype=np.uint8)
    rgba = np.empty(rgb.shape[:-1] + (4,), dtype=np.uint8)
    rgba[..., :3] = rgb
    rgba[..., 3] = 255
    return rgba.view(np.uint32)[..., 0]


class Raster:
    """A ``width`` x ``height`` RGBA image of the world box starting at (``x0``, ``z0``) at
    ``ppm`` pixels per metre; :meth:`paint` draws squares, :meth:`rgb` is the image."""

    def __init__(self, width, height, x0, z0, ppm, background=(255, 255, 255)):
        self.width, self.height = int(width), int(height)
        self.x0, self.z0, self.ppm = float(x0), float(z0), float(ppm)
        self.background = pack(background)
        self.pixels = np.empty(self.width * self.height, dtype=np.uint32)
        self.clear()

    def clear(self):
        self.pixels.fill(self.background)

    def _span(self, centre, half, size):
        """First and one-past-last pixel of each square along one axis, and the centre pixel."""
        mid = np.floor(centre)
        lo = np.minimum(np.floor(centre - half), mid)
        hi = np.maximum(np.ceil(centre + half), mid + 1.0)
        return np.clip(lo, 0, size).astype(np.int64), np.clip(hi, 0, size).astype(np.int64)

    def paint(self, x, z, side, colour):
        """Squares of side ``side`` [m] centred on (``x``, ``z``) [m], each of ``colour`` (one
        packed uint32 per particle, or one for all: see :func:`pack`)."""
        if not len(x):
            return
        half = 0.5 * side * self.ppm
        i0, i1 = self._span((np.asarray(x) - self.x0) * self.ppm, half, self.width)
        j0, j1 = self._span(self.height - (np.asarray(z) - self.z0) * self.ppm, half, self.height)
        ni, nj = i1 - i0, j1 - j0
        keep = (ni > 0) & (nj > 0)          # squares wholly outside the box have an empty span
        if not keep.all():
            i0, j0, ni, nj = i0[keep], j0[keep], ni[keep], nj[keep]
            if np.ndim(colour):
                colour = np.asarray(colour)[keep]
        if not len(i0):
            return
        base = j0 * self.width + i0
        full_i, full_j = int(ni.min()), int(nj.min())
        for dj in range(int(nj.max())):
            for di in range(int(ni.max())):
                idx = base + (dj * self.width + di)
                if di < full_i and dj < full_j:     # every square has this pixel
                    self.pixels[idx] = colour
                else:
                    m = (di < ni) & (dj < nj)
                    self.pixels[idx[m]] = colour[m] if np.ndim(colour) else colour

    def rgb(self):
        """The image as a ``(height, width, 3)`` uint8 view."""
        return self.pixels.view(np.uint8).reshape(self.height, self.width, 4)[..., :3]
