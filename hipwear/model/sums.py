"""Sums over the cup's nodes, all in the calling thread.

numpy's `@` and `dot` hand float vectors to BLAS, and OpenBLAS wakes its threads for the vectors of
a 20k-node mesh; they then spin on the other cores for a while after the product, through whatever
runs next (the C core's next cycle: a run's CPU time doubled, and two sweep workers on two cores each
took 2.5 times as long, measured). einsum without `optimize` sums in its own loops, in this thread;
in_node_order sums one term after another, as the C core does (numpy.cumsum is sequential).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def weighted_sum(values: NDArray[np.float64], weights: NDArray[np.float64]) -> float:
    """sum_i values_i weights_i (a volume from depths and areas, say)."""
    return float(np.einsum("i,i->", values, weights))


def weighted_sums(rows: NDArray[np.float64], weights: NDArray[np.float64]) -> NDArray[np.float64]:
    """sum_j rows_ij weights_j for every row i (the volumes of several laws at once)."""
    return np.einsum("ij,j->i", rows, weights)


def in_node_order(terms: NDArray[np.float64]) -> float:
    """sum_i terms_i added one after another in node order, as the C core's loops (the same bits)."""
    return float(np.cumsum(terms)[-1]) if terms.size else 0.0


def resultant(weights: NDArray[np.float64], vectors: NDArray[np.float64]) -> NDArray[np.float64]:
    """sum_i weights_i vectors_i (N,) x (N, 3) -> (3,), each component in node order (in_node_order)."""
    return np.array([in_node_order(weights * vectors[:, k]) for k in range(vectors.shape[1])])


def in_frame(vectors: NDArray[np.float64], frame: NDArray[np.float64]) -> NDArray[np.float64]:
    """vectors (N, 3) @ frame (3, 3): their components along the frame's columns."""
    return np.einsum("ij,jk->ik", vectors, frame)
