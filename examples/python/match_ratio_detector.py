"""The smallest useful detector, in Python: Lowe's ratio test on the two best
matches, the twin of the C++ match_ratio detector (bench/live_latency.cpp
measures what calling Python costs per step by running both)."""
import math

import advpr


@advpr.detector("py_match_ratio", summary="flags a best/second-best distance ratio above a threshold (Python twin of match_ratio)",
                params=[advpr.param("threshold", 0.9, min=0.0, max=1.0, doc="ratio above which a query is flagged")])
class MatchRatio:
    needs_distances = False  # reads the two best distances only

    def __init__(self, threshold):
        self.threshold = threshold

    def detect(self, step):
        ratio = step.best_distance / step.second_distance if step.second_distance > 0 else 1.0
        score = ratio if math.isfinite(ratio) else 1.0
        return score > self.threshold, score
