#!/usr/bin/env python3
"""Claxton et al.'s integrity MLP trained by advpr (LibTorch, C++) against
the same network, data size, batch (8), optimiser (Adam, 1e-5) and loss in
PyTorch eager, as the authors' code trains it (QVPR/pyaarapsi nn_helpers).

  /usr/bin/python3 bench/integrity_mlp_vs_torch.py torch EXAMPLES EPOCHS
      trains in PyTorch eager; prints "torch N examples x E epochs: S s"

The C++ side is build/bin/advpr_bench_integrity_mlp train EXAMPLES EPOCHS;
tools' farm-bench times the two commands in alternating pairs
(docs/performance.md). Both use LibTorch's default intra-op threads (one
per core).
"""
import sys
import time

import torch


def main():
    if len(sys.argv) != 4 or sys.argv[1] != "torch":
        sys.exit(__doc__)
    examples, epochs = int(sys.argv[2]), int(sys.argv[3])
    torch.manual_seed(1)
    g = torch.Generator().manual_seed(7)
    labels = (torch.arange(examples) % 2).float().unsqueeze(1)
    x = torch.randn(examples, 192, generator=g) + 0.3 * labels * (torch.arange(192) % 3 == 0).float()
    weight = torch.where(labels == 1, torch.tensor(6.0), torch.tensor(1.0))
    layers = [torch.nn.Linear(192, 128)]
    for _ in range(3):
        layers += [torch.nn.ReLU(), torch.nn.Dropout(0.1), torch.nn.Linear(128, 128)]
    layers += [torch.nn.ReLU(), torch.nn.Dropout(0.1), torch.nn.Linear(128, 1), torch.nn.Sigmoid()]
    net = torch.nn.Sequential(*layers)
    adam = torch.optim.Adam(net.parameters(), lr=1e-5)
    loader = torch.utils.data.DataLoader(torch.utils.data.TensorDataset(x, labels, weight), batch_size=8, shuffle=True)
    start = time.perf_counter()
    net.train()
    for _ in range(epochs):
        for xb, yb, wb in loader:
            loss = (wb * (yb - net(xb)) ** 2).mean()
            adam.zero_grad()
            loss.backward()
            adam.step()
    print(f"torch {examples} examples x {epochs} epochs: {time.perf_counter() - start:.3f} s")


if __name__ == "__main__":
    main()
