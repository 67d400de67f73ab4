#!/usr/bin/env python3
"""Byte-for-byte comparison of two advpr output folders, as sharding promises.

Every file must be identical except record.json, whose provenance fields
(host, times, how many processes) differ by nature, and plan.json, whose
command says how it was launched; those are dropped and the rest compared
exactly. Lock files are ignored (empty, left by fcntl locks).

  distributed_compare.py A B                  one setup: everything else identical
  distributed_compare.py --across-setups A B  shards from other folders, caches and
      thread counts (issue 24): the result files identical; the resolved manifest,
      plan.json and the record's paths, overrides and threads may differ, and the
      record's result_hash (what the numbers depend on) must not
"""
import json
import os
import sys

VOLATILE = {"host", "hosts", "started", "finished", "seconds", "simulation_seconds", "steps_per_second",
            "hardware_threads"}
VOLATILE_DESCRIPTOR = {"seconds", "cached"}
SETUP = {"resolved_manifest", "manifest_hash", "overrides", "threads", "manifest_file"}
SETUP_DESCRIPTOR = {"reference_features", "query_features"}
SETUP_FILES = {"manifest.resolved.yaml", "plan.json"}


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


def plan(path):
    with open(path) as f:
        p = json.load(f)
    p.pop("command", None)
    return p


def main(a, b, across_setups=False):
    volatile, volatile_descriptor = VOLATILE, VOLATILE_DESCRIPTOR
    fa, fb = files(a), files(b)
    if across_setups:
        volatile, volatile_descriptor = VOLATILE | SETUP, VOLATILE_DESCRIPTOR | SETUP_DESCRIPTOR
        fa, fb = fa - SETUP_FILES, fb - SETUP_FILES
    problems = [f"only in {a}: {p}" for p in sorted(fa - fb)] + [f"only in {b}: {p}" for p in sorted(fb - fa)]
    for p in sorted(fa & fb):
        pa, pb = os.path.join(a, p), os.path.join(b, p)
        if os.path.basename(p) == "plan.json":  # its command names how it was launched (N shards)
            if plan(pa) != plan(pb):
                problems.append(f"plan.json differs beyond its command: {p}")
        elif os.path.basename(p) == "record.json":
            if record(pa, volatile, volatile_descriptor) != record(pb, volatile, volatile_descriptor):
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
    across = "--across-setups" in sys.argv[1:]
    folders = [x for x in sys.argv[1:] if x != "--across-setups"]
    sys.exit(main(folders[0], folders[1], across))
