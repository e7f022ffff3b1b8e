"""Trilinear interpolation inside one grid cell, shared by the voxel field and the push cost field."""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def trilerp(grid, i0, i1, j0, j1, k0, k1, fx, fy, fz):
    """Value and its derivatives (per unit of fx, fy, fz) of the trilinear interpolant between the
    cell corners grid[i0|i1, j0|j1, k0|k1] at fractions (fx, fy, fz) in [0, 1]."""
    c000 = grid[i0, j0, k0]
    c100 = grid[i1, j0, k0]
    c010 = grid[i0, j1, k0]
    c110 = grid[i1, j1, k0]
    c001 = grid[i0, j0, k1]
    c101 = grid[i1, j0, k1]
    c011 = grid[i0, j1, k1]
    c111 = grid[i1, j1, k1]
    c00 = c000 * (1 - fx) + c100 * fx
    c10 = c010 * (1 - fx) + c110 * fx
    c01 = c001 * (1 - fx) + c101 * fx
    c11 = c011 * (1 - fx) + c111 * fx
    c0 = c00 * (1 - fy) + c10 * fy
    c1 = c01 * (1 - fy) + c11 * fy
    v = c0 * (1 - fz) + c1 * fz
    dx = ((c100 - c000) * (1 - fy) + (c110 - c010) * fy) * (1 - fz) + (
        (c101 - c001) * (1 - fy) + (c111 - c011) * fy
    ) * fz
    dy = (c10 - c00) * (1 - fz) + (c11 - c01) * fz
    dz = c1 - c0
    return v, dx, dy, dz
