#!/usr/bin/python3
"""Can a cheap bound skip most of the attacked re-scoring? (issue 13, part 1)

The batched matcher re-scores every attacked query against every reference:
k x N multiply-adds for k changed dimensions, in a fixed order, so that the
results are bit-identical to the per-query path. The only way to do less
work and stay bit-identical is to skip references that provably cannot
become the best or second best, and re-score the rest exactly. This script
measures how many references each rigorous lower bound on the attacked key
(squared Euclidean distance) leaves in play, on real descriptors, for the
paradigm's eight attacks (paper III-A; fraction uniform in [0.1, 0.5],
values uniform over the reference's range, as experiments/common/paradigm.yaml):

  triangle  |q' - r| >= |q - r| - |q' - q|     (1 op per reference)
  groups    |delta . r| <= sum_g |delta_g| |r_g| over G dimension groups
            (G ops per reference, per-group norms precomputed)
  pca       delta . r = delta . mu + (P^T delta) . z_r + delta . res_r with
            |delta . res_r| <= |delta| |res_r| for the top-m principal
            components P of the references (m ops per reference)

A reference survives when its bound is below the query's final second-best
key (what ReferenceIndex returns; against the best key alone -- enough for the
index -- in brackets). Rounding slack, which a real kernel must add, is
left out: it only makes more references survive.

usage: /usr/bin/python3 bench/pruning_bounds.py REFERENCE.npy QUERY.npy
       [--queries 60] [--components 32] [--groups 16] [--seed 1]
(the feature cache of a run: ~/.cache/advpr/<descriptor>-reference-*.npy and
-query-*.npy)
"""
import argparse
import sys

import numpy as np


def attacked(kind, placement, q, ref, queries, value_range, rng):
    d = q.size
    k = max(1, round(rng.uniform(0.1, 0.5) * d))
    if placement == "noise":
        locations = np.sort(rng.choice(d, k, replace=False))
    else:
        start = rng.integers(d - k + 1)
        locations = np.arange(start, start + k)
    out = q.copy()
    if kind == "flat":
        out[locations] = rng.uniform(*value_range)
    elif kind == "random":
        out[locations] = rng.uniform(*value_range, size=k)
    elif kind == "query":
        out[locations] = queries[rng.integers(len(queries))][locations]
    else:  # reference
        out[locations] = ref[rng.integers(len(ref))][locations]
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("reference")
    ap.add_argument("query")
    ap.add_argument("--queries", type=int, default=60, help="attacked queries per attack")
    ap.add_argument("--components", type=int, default=32)
    ap.add_argument("--groups", type=int, default=16)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    ref = np.load(args.reference).astype(np.float64)
    queries = np.load(args.query).astype(np.float64)
    if ref.ndim != 2 or queries.ndim != 2 or ref.shape[1] != queries.shape[1]:
        sys.exit(f"expected two N x D matrices with the same D, got {ref.shape} and {queries.shape}")
    n, d = ref.shape
    if d % args.groups:
        sys.exit(f"--groups {args.groups} does not divide the dimension {d}")
    rng = np.random.default_rng(args.seed)
    value_range = (ref.min(), ref.max())
    ref_sq = (ref * ref).sum(1)
    mean = ref.mean(0)
    _, sing, vt = np.linalg.svd(ref - mean, full_matrices=False)
    basis = vt[: args.components].T
    coords = (ref - mean) @ basis
    residual = np.linalg.norm(ref - mean - coords @ basis.T, axis=1)
    group_norms = np.sqrt((ref.reshape(n, args.groups, -1) ** 2).sum(2))
    captured = (sing[: args.components] ** 2).sum() / (sing**2).sum()
    print(f"{n} references x {d} dims; top {args.components} components hold {captured:.0%} of the variance")
    print("share of references no bound excludes (vs second best [vs best]):")
    print(f"{'attack':<18}{'triangle':>16}{'groups':>16}{'pca':>16}")
    for kind in ("flat", "random", "query", "reference"):
        for placement in ("noise", "patch"):
            shares = {"triangle": [], "groups": [], "pca": []}
            for _ in range(args.queries):
                q = queries[rng.integers(len(queries))]
                qa = attacked(kind, placement, q, ref, queries, value_range, rng)
                delta = qa - q
                norm_delta = np.linalg.norm(delta)
                keys = (qa * qa).sum() - 2 * ref @ qa + ref_sq
                best, second = np.partition(keys, 1)[:2]
                clean = (q * q).sum() - 2 * ref @ q + ref_sq
                shift = (qa * qa).sum() - (q * q).sum()
                bounds = {
                    "triangle": np.maximum(np.sqrt(np.maximum(clean, 0)) - norm_delta, 0) ** 2,
                    "groups": clean + shift
                    - 2 * group_norms @ np.sqrt((delta.reshape(args.groups, -1) ** 2).sum(1)),
                    "pca": clean + shift
                    - 2 * (delta @ mean + coords @ (basis.T @ delta) + norm_delta * residual),
                }
                for name, bound in bounds.items():
                    shares[name].append(((bound < second).mean(), (bound < best).mean()))
            cells = "".join(
                f"{np.mean([s for s, _ in v]):>9.0%} [{np.mean([b for _, b in v]):>3.0%}]" for v in shares.values()
            )
            print(f"{kind + '-' + placement:<18}{cells}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
