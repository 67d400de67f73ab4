#!/usr/bin/python3
"""VPR-Bench's ground truth as advpr positions: turns a data set's
ground_truth_new.npy (a NumPy object array of [query_index, [correct
reference indices]] rows, saved with pickling, as VPR-Bench ships it) into two
positions CSVs, one per traverse, for `positions.from: csv`.

A reference image's position is its index and a query's the middle of its
window of correct references (a window cut short at either end of the route
keeps its width's middle); the tolerance is the windows' half-width, printed
at the end. The script checks that this reproduces every one of VPR-Bench's
verdicts -- the references within the tolerance of each query are exactly
its correct ones -- which holds for the sequential data sets (Gardens Point,
Nordland, Corridor, ESSEX3IN1, ...: each query's correct references are the
frames within k of it). A data set where it does not (a place seen twice,
windows of several widths) is refused, naming the query, because advpr's
positions lie along one route.

  /usr/bin/python3 tools/vpr_bench_positions.py DATASET_DIR OUT_DIR
  (DATASET_DIR holds ref/, query/ and ground_truth_new.npy; OUT_DIR gets
   reference.csv and query.csv, `file,x,y` with y = 0)
"""
import os
import sys

import numpy as np


def image_names(folder):
    names = sorted(n for n in os.listdir(folder) if os.path.splitext(n)[1].lower() in (".jpg", ".jpeg", ".png"))
    if not names:
        raise SystemExit(f"{folder}: no images")
    return names


def windows(gt_file, queries, references):
    """Each query's correct references as (first, last), checked to be one run of indices."""
    rows = np.load(gt_file, allow_pickle=True)
    out = {}
    for line, row in enumerate(rows):
        if len(row) != 2:
            raise SystemExit(f"{gt_file}: row {line} is {row!r}, not [query_index, [reference indices]]")
        query, correct = int(row[0]), sorted(int(r) for r in np.atleast_1d(row[1]))
        if not 0 <= query < queries:
            raise SystemExit(f"{gt_file}: row {line}: query index {query} is outside the {queries} query images")
        if not correct or correct[0] < 0 or correct[-1] >= references:
            raise SystemExit(f"{gt_file}: row {line}: query {query}'s references {correct} are not indices of the "
                             f"{references} reference images")
        if correct != list(range(correct[0], correct[-1] + 1)):
            raise SystemExit(f"{gt_file}: row {line}: query {query}'s correct references {correct} are not one run of "
                             "consecutive frames; advpr's positions lie along one route, so this data set needs its "
                             "own positions (a CSV of x, y)")
        if query in out:
            raise SystemExit(f"{gt_file}: row {line}: query {query} is listed twice")
        out[query] = (correct[0], correct[-1])
    missing = sorted(set(range(queries)) - set(out))
    if missing:
        raise SystemExit(f"{gt_file}: queries {missing[:5]}{'...' if len(missing) > 5 else ''} have no row")
    return out


def centres(gt, references):
    """Each query's position and the half-width k that gives exactly its window, checked."""
    k = max((b - a) / 2 for a, b in gt.values())
    out = {}
    for query, (a, b) in gt.items():
        centre = b - k if a == 0 and b - a < 2 * k else a + k if b == references - 1 and b - a < 2 * k else (a + b) / 2
        if centre != int(centre):
            raise SystemExit(f"query {query}: its window {a}..{b} has no frame at its middle; advpr places a query at "
                             "a reference frame, so windows of an even number of frames need positions of their own")
        within = [r for r in range(references) if abs(r - centre) <= k]
        if within != list(range(a, b + 1)):
            raise SystemExit(f"query {query}: its correct references {a}..{b} are not the frames within {k} of one "
                             "position; windows of several widths have no single tolerance, so give this data set "
                             "its own positions (a CSV of x, y)")
        out[query] = centre
    return out, k


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    dataset, out = sys.argv[1:]
    refs, queries = image_names(os.path.join(dataset, "ref")), image_names(os.path.join(dataset, "query"))
    position, tolerance = centres(windows(os.path.join(dataset, "ground_truth_new.npy"), len(queries), len(refs)),
                                  len(refs))
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "reference.csv"), "w") as f:
        f.write("file,x,y\n" + "".join(f"{name},{i},0\n" for i, name in enumerate(refs)))
    with open(os.path.join(out, "query.csv"), "w") as f:
        f.write("file,x,y\n" + "".join(f"{name},{int(position[i])},0\n" for i, name in enumerate(queries)))
    print(f"{out}: {len(refs)} references, {len(queries)} queries; tolerance: {tolerance} frames gives VPR-Bench's "
          "verdicts (dataset.tolerance, positions.from: csv)")


if __name__ == "__main__":
    main()
