#!/usr/bin/env python3
"""Checks trimo's layering from its sources, independently of the build.

The layers are the folders in the order src/trimo/CMakeLists.txt adds them,
lowest first. A library may link only libraries of lower layers (its
CMakeLists.txt's DEPS and PRIVATE_DEPS), and its code (every .h and .cc
of the folder but the tests and fuzzers) may include trimo headers only of
its own folder or of a library it links, directly or through another.

  check_layers.py SRC_TRIMO            check, print each breach, exit 1 if any
  check_layers.py --self-test SRC_TRIMO  also check that a breach is found
"""

import pathlib
import re
import shutil
import sys
import tempfile

KEYWORDS = {"NAME", "SRCS", "DEPS", "PRIVATE_DEPS", "ALWAYS", "TIMEOUT", "ARGS"}


def layer_order(root):
    text = (root / "CMakeLists.txt").read_text()
    text = re.sub(r"#.*", "", text)
    return re.findall(r"add_subdirectory\((\w+)\)", text)


def libraries(folder):
    """trimo_add_library(NAME x ... DEPS a b PRIVATE_DEPS c) of a folder:
    {name: set of trimo_* it links}."""
    text = re.sub(r"#.*", "", (folder / "CMakeLists.txt").read_text())
    # set(VAR ...) and list(APPEND VAR ...), expanded where ${VAR} is used.
    variables = {}
    for kind, var, words in re.findall(
            r"(set|list)\((?:APPEND\s+)?(\w+)\s+(.*?)\)", text, re.S):
        if kind == "set":
            variables[var] = words
        else:
            variables[var] = variables.get(var, "") + " " + words
    text = re.sub(r"\$\{(\w+)\}", lambda m: variables.get(m.group(1), ""),
                  text)
    out = {}
    for call in re.findall(r"trimo_add_library\((.*?)\)", text, re.S):
        words = call.split()
        name = words[words.index("NAME") + 1]
        deps, section = set(), None
        for w in words:
            if w in KEYWORDS:
                section = w
            elif section in ("DEPS", "PRIVATE_DEPS") and w.startswith("trimo_"):
                deps.add(w)
        out[name] = deps
    # The generated messages belong to the protocol layer.
    if "add_library(trimo_protocol_messages" in text:
        out["trimo_protocol_messages"] = set()
    return out


def is_library_code(path):
    name = path.name
    return (path.suffix in (".h", ".cc") and not name.endswith("_test.cc")
            and not name.endswith("_fuzzer.cc") and not name.startswith("test_")
            and name not in ("main.cc",))


def check(root):
    order = layer_order(root)
    rank = {folder: i for i, folder in enumerate(order)}
    folder_of, deps = {}, {}
    for folder in order:
        for name, d in libraries(root / folder).items():
            folder_of[name] = folder
            deps[name] = d
    problems = []
    for name, d in sorted(deps.items()):
        for dep in sorted(d):
            if dep not in folder_of:
                problems.append(f"{name} links {dep}, which no layer defines")
            elif rank[folder_of[dep]] >= rank[folder_of[name]] and \
                    folder_of[dep] != folder_of[name]:
                problems.append(
                    f"{name} ({folder_of[name]}) links {dep} "
                    f"({folder_of[dep]}), a layer at or above its own")

    def reachable(name):
        seen, todo = set(), [name]
        while todo:
            for dep in deps.get(todo.pop(), ()):
                if dep not in seen:
                    seen.add(dep)
                    todo.append(dep)
        return {folder_of[n] for n in seen if n in folder_of}

    for folder in order:
        linked = set()
        for name in libraries(root / folder):
            linked |= reachable(name)
        for path in sorted((root / folder).iterdir()):
            if not is_library_code(path):
                continue
            for line_no, line in enumerate(path.read_text().splitlines(), 1):
                m = re.match(r'\s*#include "trimo/(\w+)/', line)
                if not m or m.group(1) == folder:
                    continue
                if m.group(1) not in linked:
                    problems.append(
                        f"{path.relative_to(root)}:{line_no}: includes "
                        f"trimo/{m.group(1)}/, a library {folder} does not link")
    return problems


def self_test(root):
    """A copy of the tree with calib including the simulator must fail."""
    with tempfile.TemporaryDirectory() as tmp:
        copy = pathlib.Path(tmp) / "trimo"
        shutil.copytree(root, copy, ignore=shutil.ignore_patterns("*.o"))
        target = copy / "calib" / "calibration.cc"
        target.write_text('#include "trimo/sim/rig.h"\n' + target.read_text())
        found = check(copy)
        if not any("calibration.cc:1: includes trimo/sim/" in p for p in found):
            return ["self-test: calib including the simulator was not found"]
        cmake = copy / "calib" / "CMakeLists.txt"
        cmake.write_text(cmake.read_text().replace(
            "DEPS trimo_geometry", "DEPS trimo_sim trimo_geometry", 1))
        found = check(copy)
        if not any("trimo_calib (calib) links trimo_sim" in p for p in found):
            return ["self-test: calib linking the simulator was not found"]
    return []


def main(argv):
    args = [a for a in argv[1:] if a != "--self-test"]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    root = pathlib.Path(args[0])
    problems = check(root)
    if "--self-test" in argv:
        problems += self_test(root)
    for p in problems:
        print(p, file=sys.stderr)
    if not problems:
        print(f"layers: {', '.join(layer_order(root))}: no breach")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
