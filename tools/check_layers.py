#!/usr/bin/env python3
"""The kernel's layers, checked: no include runs from a lower layer up to a
higher one, and plugins include the plugin API alone (docs/architecture.md).

Each folder of core/src is a layer; each public header core/include/advpr/X.hpp
belongs to the layer that defines it. Allowed exceptions are the lines of the
"Layering exceptions" list in docs/architecture.md, each with its reason:
    - `core/src/FOLDER/FILE` -> `INCLUDED`: why
Usage: check_layers.py [SOURCE_ROOT]   (exit 1 on a violation, naming the file and line)
"""
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import source_check  # noqa: E402

LAYERS = {"base": 0, "api": 1, "config": 2, "data": 2, "match": 2, "metrics": 2, "record": 2, "codecs": 2,
          "plugin": 3, "conformance": 3, "describe": 4, "loop": 5, "live": 6, "results": 6, "run": 7, "db": 7}
PUBLIC = {
    "base": "enum_names atomic_file error hash interrupt large_buffers parallel version",
    "api": "params rng features match attack attack_space location_attack defence descriptor detector learned_detector "
           "navigator place_matcher plugin preprocessing image_io feature_io dataset",
    "config": "manifest", "data": "synthetic", "match": "reference_index", "metrics": "metrics roc",
    "plugin": "registry plugin_use conformance", "describe": "descriptor_data", "loop": "paradigm", "live": "live", "results": "results", "run": "experiment", "db": "results_db",
}
HEADER_LAYER = {f"advpr/{h}.hpp": folder for folder, names in PUBLIC.items() for h in names.split()}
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
    if text in HEADER_LAYER:
        return HEADER_LAYER[text]
    if text.startswith("advpr/"):
        return None  # unknown public header: reported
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
                           ("core/include/advpr", lambda rel: HEADER_LAYER.get("advpr/" + rel, "?"))):
        for folder, _, names in os.walk(os.path.join(root, base)):
            for name in names:
                if name.endswith((".cpp", ".hpp")):
                    path = os.path.join(folder, name)
                    files.append((path, layer_of(os.path.relpath(path, os.path.join(root, base)))))
    for path, mine in files:
        rel = os.path.relpath(path, root)
        if mine not in LAYERS:
            problems.append(f"{rel}: in no layer; add its folder or header to tools/check_layers.py")
            continue
        for n, text in includes(path):
            theirs = layer_of_include(text)
            if theirs is None:
                problems.append(f"{rel}:{n}: <{text}> belongs to no layer; add it to PUBLIC in tools/check_layers.py")
            elif theirs and LAYERS[theirs] > LAYERS[mine]:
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
                theirs = HEADER_LAYER.get(text, "")
                if text.startswith("advpr/") and (not theirs or LAYERS[theirs] > LAYERS["api"]) and (rel, text) not in allowed:
                    problems.append(f"{rel}:{n}: a plugin includes {text}, which is not the plugin API (base/ and api/ headers)")
                if text.startswith("../"):
                    problems.append(f"{rel}:{n}: a plugin includes another plugin folder's {text}; share it through plugins/common/")
    for rel, text in sorted(allowed - used):
        problems.append(f"docs/architecture.md: the exception {rel} -> {text} no longer happens; remove it")
    source_check.finish(problems, f"layers: {len(files)} kernel files, {len(used)} listed exceptions, no include runs up a layer")


if __name__ == "__main__":
    main(source_check.source_root(sys.argv))
