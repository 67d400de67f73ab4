#!/usr/bin/env python3
"""Byte-for-byte comparison of two advpr output folders, as sharding promises.

Every file must be identical except record.json, whose provenance fields
(host, times, how many processes) differ by nature; those are dropped and
the rest compared exactly. Lock files are ignored (empty, left by fcntl locks).
"""
import json
import os
import sys

VOLATILE = {"host", "hosts", "started", "finished", "seconds", "simulation_seconds", "steps_per_second",
            "hardware_threads"}
VOLATILE_DESCRIPTOR = {"seconds", "cached"}


def files(root):
    out = set()
    for folder, _, names in os.walk(root):
        for name in names:
            if name.endswith(".lock"):
                continue
            out.add(os.path.relpath(os.path.join(folder, name), root))
    return out


def record(path, volatile=VOLATILE, volatile_descriptor=VOLATILE_DESCRIPTOR):
    """record.json without its provenance fields."""
    with open(path) as f:
        r = json.load(f)
    for k in volatile:
        r.pop(k, None)
    for d in r.get("descriptors", []):
        for k in volatile_descriptor:
            d.pop(k, None)
    return r


def main(a, b):
    fa, fb = files(a), files(b)
    problems = [f"only in {a}: {p}" for p in sorted(fa - fb)] + [f"only in {b}: {p}" for p in sorted(fb - fa)]
    for p in sorted(fa & fb):
        pa, pb = os.path.join(a, p), os.path.join(b, p)
        if os.path.basename(p) == "record.json":
            if record(pa) != record(pb):
                problems.append(f"record.json differs beyond provenance: {p}")
        elif open(pa, "rb").read() != open(pb, "rb").read():
            problems.append(f"differs: {p}")
    if not fa:
        problems.append(f"{a} holds no files")
    for line in problems:
        print(line)
    print(f"compared {len(fa & fb)} files: {'identical' if not problems else f'{len(problems)} problems'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
