#!/usr/bin/env python3
"""The kernel's layers, checked: no include runs from a lower layer up to a
higher one, and plugins include the plugin API alone (docs/architecture.md).

A file's layer follows from its path: each folder of core/src is a layer, and
core/include/advpr/ is the plugin API (base/ and api/, libadvpr_api.so, one
floor here), so `<advpr/X.hpp>` is the floor and `"FOLDER/X.hpp"` is FOLDER's
layer. Allowed exceptions are the lines of the "Layering exceptions" list in
docs/architecture.md, each with its reason:
    - `core/src/FOLDER/FILE` -> `INCLUDED`: why
Usage: check_layers.py [SOURCE_ROOT]   (exit 1 on a violation, naming the file and line)
"""
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import source_check  # noqa: E402

# The order of the layers (docs/architecture.md, "Layers"); base/ and api/ are
# the plugin API's library and its public headers, one floor.
LAYERS = {"base": 1, "api": 1, "config": 2, "data": 2, "match": 2, "metrics": 2, "record": 2, "codecs": 2,
          "plugin": 3, "conformance": 3, "describe": 4, "loop": 5, "live": 6, "results": 6, "run": 7, "db": 7}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
EXCEPTION = re.compile(r"^- `([^`]+)` -> `([^`]+)`: \S")


def exceptions(root):
    allowed, inside = set(), False
    with open(os.path.join(root, "docs/architecture.md")) as f:
        for line in f:
            if line.startswith("### Layering exceptions"):
                inside = True
            elif inside and line.startswith("#"):
                break
            elif inside and (m := EXCEPTION.match(line)):
                allowed.add((m.group(1), m.group(2)))
    return allowed


def layer_of_include(text):
    """The layer of an included path: the plugin API for <advpr/...>, FOLDER's for "FOLDER/..."
    (core/src), "" for anything else (the standard library, OpenCV, a file beside the includer)."""
    if text.startswith("advpr/"):
        return "api"
    top = text.split("/")[0]
    return top if top in LAYERS and "/" in text else ""


def includes(path):
    with open(path, errors="replace") as f:
        for n, line in enumerate(f, 1):
            if m := INCLUDE.match(line):
                yield n, m.group(1)


def main(root):
    allowed, problems, used = exceptions(root), [], set()
    files = []
    for base, layer_of in (("core/src", lambda rel: rel.split("/")[0]),
                           ("core/include/advpr", lambda rel: "api")):
        for folder, _, names in os.walk(os.path.join(root, base)):
            for name in names:
                if name.endswith((".cpp", ".hpp")):
                    path = os.path.join(folder, name)
                    files.append((path, layer_of(os.path.relpath(path, os.path.join(root, base)))))
    for path, mine in files:
        rel = os.path.relpath(path, root)
        if mine not in LAYERS:
            problems.append(f"{rel}: in no layer; add its folder to LAYERS in tools/check_layers.py")
            continue
        for n, text in includes(path):
            theirs = layer_of_include(text)
            if theirs and LAYERS[theirs] > LAYERS[mine]:
                if (rel, text) in allowed:
                    used.add((rel, text))
                else:
                    problems.append(f"{rel}:{n}: includes {text} ({theirs}/, layer {LAYERS[theirs]}) from {mine}/ "
                                    f"(layer {LAYERS[mine]}); move the code down, or list the include with its reason "
                                    f"under 'Layering exceptions' in docs/architecture.md")
    # Plugins see the plugin API (base and api layers) and their own folder; never another plugin folder.
    for folder, _, names in os.walk(os.path.join(root, "plugins")):
        for name in names:
            if not name.endswith((".cpp", ".hpp")):
                continue
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, root)
            for n, text in includes(path):
                theirs = layer_of_include(text)
                if theirs and LAYERS[theirs] > LAYERS["api"] and (rel, text) not in allowed:
                    problems.append(f"{rel}:{n}: a plugin includes {text}, a kernel header; plugins see the plugin API "
                                    f"(<advpr/...>) alone")
                if text.startswith("../"):
                    problems.append(f"{rel}:{n}: a plugin includes another plugin folder's {text}; share it through plugins/common/")
    for rel, text in sorted(allowed - used):
        problems.append(f"docs/architecture.md: the exception {rel} -> {text} no longer happens; remove it")
    source_check.finish(problems, f"layers: {len(files)} kernel files, {len(used)} listed exceptions, no include runs up a layer")


if __name__ == "__main__":
    main(source_check.source_root(sys.argv))
