"""A detector written in Python with scikit-learn: an isolation forest on
statistics of the distance row, fitted on the training rows of the clean calibration queries the robot
has driven before (the held-out split, docs/detectors.md) and flagging a
step whose row is as unusual as the `false_alarm` share of the clean
tuning rows.

Why these statistics: an attacked query's descriptor moves away from every
reference at once, so its best distance, the gap to the runner-up and the
spread of its row differ from a clean query's (paper III-B's feature-space
attacks all replace a share of the descriptor's values).
"""
import numpy as np
from sklearn.ensemble import IsolationForest

import advpr


def row_statistics(distances, best, second):
    """Six numbers per step; `distances` is one row, or a matrix of rows."""
    d = np.atleast_2d(np.asarray(distances, dtype=np.float64))
    best = np.atleast_1d(np.asarray(best, dtype=np.float64))
    second = np.atleast_1d(np.asarray(second, dtype=np.float64))
    mean, std = d.mean(axis=1), d.std(axis=1)
    return np.column_stack([best, second / np.maximum(best, 1e-12), mean, std,
                            (mean - best) / np.maximum(std, 1e-12), np.median(d, axis=1)])


@advpr.detector("py_isolation_forest", summary="isolation forest (scikit-learn) on distance-row statistics",
                params=[advpr.param("false_alarm", 0.1, min=0.001, max=0.5,
                                    doc="share of clean calibration steps flagged (sets the threshold)"),
                        advpr.param("trees", 100, min=10, max=2000, doc="trees in the forest"),
                        advpr.param("seed", 0, min=0, doc="the forest's random_state")])
class IsolationForestDetector:
    needs_distances = True

    def __init__(self, false_alarm, trees, seed):
        self.false_alarm, self.trees, self.seed = false_alarm, trees, seed
        self.forest = None

    def fit(self, setup):
        # Fit the forest on the training rows and set the threshold on the tuning rows (held apart:
        # a threshold set on the rows the forest was fitted on flags fewer clean steps than it says).
        rows, tune = setup.calibration_distances, setup.calibration_tune
        train_rows, tune_rows = rows[~tune], rows[tune]
        if train_rows.shape[0] < 10 or tune_rows.shape[0] < 5:
            raise ValueError("py_isolation_forest needs at least 10 training and 5 tuning clean calibration "
                             f"queries, got {train_rows.shape[0]} and {tune_rows.shape[0]} "
                             "(dataset.calibration, or calibration.share of the query traverse)")
        ordered = np.sort(train_rows, axis=1)
        self.forest = IsolationForest(n_estimators=self.trees, random_state=self.seed).fit(
            row_statistics(train_rows, ordered[:, 0], ordered[:, 1]))
        ordered = np.sort(tune_rows, axis=1)
        scores = -self.forest.score_samples(row_statistics(tune_rows, ordered[:, 0], ordered[:, 1]))
        self.threshold = float(np.quantile(scores, 1.0 - self.false_alarm))  # larger = more unusual

    def detect(self, step):
        x = row_statistics(step.distances, step.best_distance, step.second_distance)
        score = float(-self.forest.score_samples(x)[0])
        return score > self.threshold, score
