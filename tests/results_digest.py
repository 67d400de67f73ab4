#!/usr/bin/env python3
"""Digests of an advpr output folder, to prove a refactoring changed no result.

`results_digest.py write FOLDER OUT.json` records a sha256 per file;
`results_digest.py check FOLDER RECORDED.json` compares a new run against it.
record.json loses its provenance (host, times, git hash, paths) first, as in
distributed_compare.py; lock files and the rendered report's images (whose
metadata name matplotlib's version) are left out, and so is the report
folder's list of its own files (report/.advpr-report, added in session 14).
A trained detector model (detectors/*.yml) loses its training key, which
digests kAbiVersion (a model trained under another ABI is retrained, not
reused), and the paths of the feature caches it was trained from, whose
names digest it too; record.json loses its abi_version. An ABI bump (issue
27's, issue 39's to 9) changes those and nothing else, as the identical
scores those models give show.
"""
import hashlib
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import distributed_compare  # noqa: E402

# inputs_hash digests the plugin libraries too: any rebuild (a relink) changes it.
# result_hash (issue 24) is a key added after the digests were recorded.
VOLATILE = distributed_compare.VOLATILE | {"git_hash", "overrides", "manifest_file", "inputs_hash", "result_hash",
                                           "abi_version"}
VOLATILE_DESCRIPTOR = distributed_compare.VOLATILE_DESCRIPTOR | {"reference_features", "query_features"}
SKIPPED_SUFFIXES = (".lock", ".png", ".svg", ".html")


def normalised_record(path):
    r = distributed_compare.record(path, VOLATILE, VOLATILE_DESCRIPTOR)
    return json.dumps(r, sort_keys=True).encode()


def normalised_model(path):
    # FileStorage quotes a key that opens with a digit: strip it either way.
    text = re.sub(rb'(?m)^   key: "?[0-9a-f]+"?\n', b"", open(path, "rb").read())
    return re.sub(rb'(?m)^   (reference|query)_features: .*\n', b"", text)


def digests(root):
    out = {}
    for folder, _, names in os.walk(root):
        for name in names:
            if name.endswith(SKIPPED_SUFFIXES) or name in ("manifest.resolved.yaml", "plan.json", ".advpr-report"):
                continue
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, root)
            if name == "record.json":
                data = normalised_record(path)
            elif os.path.basename(folder) == "detectors" and name.endswith(".yml"):
                data = normalised_model(path)
            else:
                data = open(path, "rb").read()
            out[rel] = hashlib.sha256(data).hexdigest()
    return dict(sorted(out.items()))


def main(argv):
    if len(argv) != 4 or argv[1] not in ("write", "check"):
        sys.exit(__doc__)
    now = digests(argv[2])
    if not now:
        sys.exit(f"{argv[2]} holds no results")
    if argv[1] == "write":
        with open(argv[3], "w") as f:
            json.dump(now, f, indent=1)
            f.write("\n")
        return
    with open(argv[3]) as f:
        recorded = json.load(f)
    problems = [f"only recorded: {p}" for p in recorded if p not in now]
    problems += [f"new file: {p}" for p in now if p not in recorded]
    problems += [f"differs: {p}" for p in now if p in recorded and now[p] != recorded[p]]
    for line in problems:
        print(f"{argv[2]}: {line}")
    if problems:
        sys.exit(1)
    print(f"{argv[2]}: {len(now)} files identical to {argv[3]}")


if __name__ == "__main__":
    main(sys.argv)
