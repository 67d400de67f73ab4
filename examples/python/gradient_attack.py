"""An attack written in Python with PyTorch: in feature space, it moves the
query's descriptor away from the reference it matches, along the gradient of
that distance (computed by autograd), at the `fraction` of locations where
the gradient is largest, as far as the reference's value range allows -- a
one-step, L0-limited version of FGSM on the descriptor itself.

It sees what a feature-space adversary of the paper sees: the query it
perturbs and the reference database (read-only); not the true position.
"""
import numpy as np
import torch

import advpr


@advpr.attack("py_gradient", space="feature", summary="pushes the descriptor off its match along autograd's gradient",
              params=[advpr.param("step", 1.0, min=0.0, max=1.0,
                                  doc="share of the way to the edge of the value range each location moves")])
class GradientAttack:
    def __init__(self, step):
        self.step = step

    def attack_features(self, q, ctx):
        query = torch.from_numpy(np.array(q, dtype=np.float32)).requires_grad_(True)
        reference = torch.from_numpy(np.array(ctx.reference))  # a copy: advpr's view is read-only
        with torch.no_grad():
            nearest = int(torch.cdist(query[None], reference)[0].argmin())
        distance = torch.sum((query - reference[nearest]) ** 2)
        (gradient,) = torch.autograd.grad(distance, query)
        count = max(1, int(round(ctx.fraction * q.shape[0])))
        chosen = np.sort(torch.topk(gradient.abs(), count).indices.numpy())
        direction = np.sign(gradient.numpy()[chosen])
        edge = np.where(direction >= 0, ctx.value_max, ctx.value_min)
        q[chosen] = q[chosen] + self.step * (edge - q[chosen])
        return chosen.tolist()
