#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Include rules of the layers (docs/architecture.md), checked over every #include line.

Each source file belongs to the layer of its folder; each include is resolved to a file of the
tree (beside the including file, under an include folder, or found anywhere in the tree by its
path) and so to a layer, or else is a system or third-party header:

  firmware/core  core       includes core, Eigen and the freestanding standard library only
  firmware/app   app        includes core, app, the port headers (hal/include) and the
                            freestanding standard library only
  hal/include    port       includes port headers, core math/types (earshot/math/*) and the
                            freestanding standard library only
  hal/host       hal_host   includes anything but sim_host/ and hal/mps2/ (board/)
  hal/mps2       board      includes anything but hal/host (hal_host), sim_host/ and tools/
  hal/dds        node       includes anything but hal/mps2 (board/): earshot-node is a host
                            composition root, as sim_host is
  sim_host       sim        includes anything but hal/mps2 (board/)

and no product file includes tests/. Comments are ignored. A violation is reported as
`file:line: rule: #include ...`; exit 1 if there is any, 2 on a usage error, else 0.

usage: check_includes.py [--root DIR] [--strict]
  --root DIR  the tree to check (default: the repository holding this script)
  --strict    ignore the list of known violations below (a fixture tree is checked this way)
"""
import argparse
import os
import re
import sys

# Known violations being fixed, as (file, included path). Each is reported as allowed; an entry
# that no longer matches any include fails the check, so the list cannot go stale.
KNOWN_VIOLATIONS = []

# Source folders and their layers (longest prefix first).
LAYERS = [
    ("firmware/core/", "core"),
    ("firmware/app/", "app"),
    ("firmware/testbed/", "testbed"),
    ("hal/include/", "port"),
    ("hal/host/", "hal_host"),
    ("hal/mps2/", "board"),
    ("hal/dds/", "node"),
    ("sim_host/", "sim"),
    ("tools/", "tools"),
    ("tests/", "tests"),
]
CHECKED = ("core", "app", "testbed", "port", "hal_host", "board", "node", "sim")
SOURCE_SUFFIXES = (".hpp", ".h", ".cpp", ".cc", ".c", ".inc", ".ipp", ".S")

# The freestanding (no heap, no I/O, no threads) part of the standard library, and the
# compiler's own intrinsics headers: what firmware/core may include besides itself and Eigen.
FREESTANDING = {
    "algorithm", "array", "atomic", "bit", "cassert", "cfloat", "charconv", "climits", "cmath",
    "compare", "concepts", "cstddef", "cstdint", "cstring", "initializer_list", "iterator", "limits", "new", "numbers", "numeric", "optional", "ranges",
    "ratio", "source_location", "span", "tuple", "type_traits", "utility", "variant", "version",
    "stddef.h", "stdint.h", "float.h", "limits.h", "string.h", "math.h",
    "emmintrin.h", "xmmintrin.h", "immintrin.h", "arm_acle.h", "arm_math.h",
}

# (layer of the including file) -> (layers it may not include, rule text)
FORBIDDEN = {
    "app": ({"testbed", "hal_host", "board", "sim", "tools"},
            "firmware/app includes only firmware/core, firmware/app, the port headers (hal/include) "
            "and the freestanding standard library"),
    "testbed": ({"hal_host", "board", "sim", "tools"},
                "firmware/testbed includes only firmware/core, firmware/app, the port headers and itself"),
    "hal_host": ({"sim", "board"}, "hal/host never includes sim_host/ or hal/mps2 (board/)"),
    "board": ({"hal_host", "sim", "tools"}, "hal/mps2 never includes hal/host (hal_host), sim_host/ or tools/"),
    "sim": ({"board"}, "sim_host never includes hal/mps2 (board/)"),
    "node": ({"board"}, "hal/dds never includes hal/mps2 (board/)"),
}
CORE_RULE = "firmware/core includes only firmware/core, Eigen and the freestanding standard library"
TESTS_RULE = "product code never includes tests/"
PORT_RULE = "hal/include includes only port headers and firmware/core math/types (earshot/math/*)"

INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*([<"])([^>"]+)[>"]')


def layer_of(rel):
    for prefix, layer in LAYERS:
        if rel.startswith(prefix):
            return layer
    return None


def strip_comments(text):
    """Blanks out comments, keeping the line structure (and string literals) intact."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join("\n" if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == '"' or c == "'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(text[i:j + 1])
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


class Tree:
    def __init__(self, root):
        self.root = root
        self.files = []
        self.include_dirs = []
        for dirpath, dirnames, filenames in os.walk(root):
            rel_dir = os.path.relpath(dirpath, root).replace(os.sep, "/")
            rel_dir = "" if rel_dir == "." else rel_dir + "/"
            dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d != "build" and
                                 not (rel_dir == "" and d.startswith("build")))
            if os.path.basename(dirpath) == "include":
                self.include_dirs.append(rel_dir)
            for f in sorted(filenames):
                self.files.append(rel_dir + f)
        # Product include folders first: a header of tests/ is found only when nothing else is.
        self.include_dirs.sort(key=lambda d: d.startswith("tests/"))
        self.file_set = set(self.files)

    def resolve(self, including, name):
        """The tree file an include names, or None (a system or third-party header)."""
        candidates = [os.path.dirname(including) + "/"] + self.include_dirs + [""]
        for base in candidates:
            path = os.path.normpath(base + name).replace(os.sep, "/")
            if path in self.file_set:
                return path
        # Found through an include path set elsewhere (a build file): any file ending in it.
        suffix = "/" + name.lstrip("./")
        for f in self.files:
            if f.endswith(suffix) and layer_of(f) is not None:
                return f
        return None


def check_include(layer, target, name):
    """The rule an include breaks, or None."""
    target_layer = layer_of(target) if target else None
    if target_layer == "tests":
        return TESTS_RULE
    if layer == "core":
        if target_layer == "core":
            return None
        if target is None and (name.startswith("Eigen/") or name in FREESTANDING):
            return None
        return CORE_RULE
    if layer == "port":
        if target_layer == "port":
            return None
        if target_layer == "core" and target.startswith("firmware/core/include/earshot/math/"):
            return None
        if target is None and (name.startswith("Eigen/") or name in FREESTANDING):
            return None
        return PORT_RULE
    forbidden, rule = FORBIDDEN[layer]
    if target_layer in forbidden:
        return rule
    if layer == "app" and target is None and not (name.startswith("Eigen/") or name in FREESTANDING):
        return rule  # a library beyond the freestanding standard library
    return None


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description="Checks the include rules of the layers.")
    parser.add_argument("--root", default=os.path.dirname(here))
    parser.add_argument("--strict", action="store_true")
    args = parser.parse_args()
    root = os.path.abspath(args.root)
    if not os.path.isdir(root):
        print(f"check_includes: {args.root}: not a folder", file=sys.stderr)
        return 2
    tree = Tree(root)
    known = [] if args.strict else list(KNOWN_VIOLATIONS)
    used = set()
    violations = 0
    checked = 0
    for rel in tree.files:
        layer = layer_of(rel)
        if layer not in CHECKED or not rel.endswith(SOURCE_SUFFIXES):
            continue
        checked += 1
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            text = strip_comments(f.read())
        for number, line in enumerate(text.split("\n"), start=1):
            m = INCLUDE.match(line)
            if not m:
                continue
            name = m.group(2).strip()
            target = tree.resolve(rel, name) if m.group(1) == '"' else None
            if target is None and m.group(1) == "<":
                # <...> of a tree header (an include folder on the path) counts as that header.
                for base in tree.include_dirs:
                    if base + name in tree.file_set:
                        target = base + name
                        break
            rule = check_include(layer, target, name)
            if rule is None:
                continue
            shown = f"#include {m.group(1)}{name}{'>' if m.group(1) == '<' else chr(34)}"
            where = f" ({target})" if target and target != name else ""
            if (rel, name) in known:
                used.add((rel, name))
                print(f"{rel}:{number}: allowed for now (known violation): {rule}: {shown}{where}")
                continue
            violations += 1
            print(f"{rel}:{number}: {rule}: {shown}{where}")
    for entry in known:
        if entry not in used:
            violations += 1
            print(f"{entry[0]}: known violation of {entry[1]} no longer found: remove it from "
                  f"KNOWN_VIOLATIONS in tools/check_includes.py")
    print(f"check_includes: {checked} files checked, {violations} violations")
    if checked == 0:
        print(f"check_includes: no sources found under {root}", file=sys.stderr)
        return 2
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
