#!/usr/bin/env python3
"""What clang-tidy has already found clean, so that CI can tidy every file.

clang-tidy takes 5-25 s a file here, most of it parsing Eigen, Ceres and
GoogleTest; every file of trimo on every run would add a quarter of an
hour to the suite. A file's findings depend only on its own text, the
text of the trimo headers it includes (system headers are Debian's, fixed
by the release), its compile flags, the .clang-tidy configuration and the
clang-tidy version. This script names that set of inputs by one SHA-256
key per file; tools/tidy-clean.txt lists the keys clang-tidy has found
clean. scripts/tidy.sh tidies every file whose key is not listed, and
with --record adds the keys of the files it found clean.

  tidy_cache.py keys BUILD_DIR FILE...   a "KEY FILE" line per file
  tidy_cache.py --self-test              checks that a key changes with
                                         each of its inputs, and only then
"""

import concurrent.futures
import hashlib
import json
import os
import shlex
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def compile_commands(build_dir):
    with open(os.path.join(build_dir, "compile_commands.json")) as f:
        return {os.path.realpath(e["file"]): e for e in json.load(f)}


def dependencies(entry):
    """The non-system headers the file includes, by the compiler's -MM."""
    args = shlex.split(entry["command"])
    # Drop the output and the compile step; ask for the dependencies.
    out = []
    skip = False
    for a in args:
        if skip:
            skip = False
            continue
        if a in ("-o", "-c", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a in ("-MD", "-MMD"):
            continue
        out.append(a)
    out += ["-MM", "-MG", "-c", entry["file"], "-o", "-"]
    text = subprocess.run(out, cwd=entry["directory"], check=True,
                          capture_output=True, text=True).stdout
    deps = text.replace("\\\n", " ").split(":", 1)[1].split()
    return sorted({os.path.realpath(os.path.join(entry["directory"], d))
                   for d in deps})


def relative(path):
    return os.path.relpath(path, ROOT)


def key(entry, tool_version, config):
    h = hashlib.sha256()
    h.update(tool_version.encode())
    h.update(config)
    # The flags, without the checkout's own location.
    h.update(entry["command"].replace(ROOT, "@").encode())
    for dep in dependencies(entry):
        h.update(relative(dep).encode() + b"\0")
        with open(dep, "rb") as f:
            h.update(hashlib.sha256(f.read()).digest())
    return h.hexdigest()


def self_test():
    with tempfile.TemporaryDirectory() as d:
        def write(name, text):
            with open(os.path.join(d, name), "w") as f:
                f.write(text)
        write("a.h", "int f();\n")
        write("a.cc", '#include "a.h"\n#include <vector>\nint g() { return f(); }\n')
        entry = {"directory": d, "file": os.path.join(d, "a.cc"),
                 "command": "c++ -I. -O2 -o a.o -c a.cc"}
        base = key(entry, "v1", b"config")
        assert key(entry, "v1", b"config") == base, "a key is not stable"
        assert [os.path.basename(p) for p in dependencies(entry)] == \
            ["a.cc", "a.h"], dependencies(entry)
        assert key(entry, "v2", b"config") != base, "the version is not in it"
        assert key(entry, "v1", b"other") != base, "the configuration is not in it"
        flags = dict(entry, command="c++ -I. -O3 -o a.o -c a.cc")
        assert key(flags, "v1", b"config") != base, "the flags are not in it"
        write("a.h", "int f();  // changed\n")
        assert key(entry, "v1", b"config") != base, "a header is not in it"
        write("a.h", "int f();\n")
        assert key(entry, "v1", b"config") == base, "a header's text is not all"
        write("a.cc", '#include "a.h"\nint g() { return 2 * f(); }\n')
        assert key(entry, "v1", b"config") != base, "the file is not in it"
    print("tidy_cache: self-test passed")


def main(argv):
    if argv == ["--self-test"]:
        self_test()
        return
    if len(argv) < 3 or argv[0] != "keys":
        sys.exit(__doc__)
    build_dir, files = argv[1], argv[2:]
    commands = compile_commands(build_dir)
    tool_version = subprocess.run(["clang-tidy", "--version"], check=True,
                                  capture_output=True, text=True).stdout
    with open(os.path.join(ROOT, ".clang-tidy"), "rb") as f:
        config = f.read()
    entries = []
    for name in files:
        entry = commands.get(os.path.realpath(os.path.join(ROOT, name)))
        if entry is None:
            sys.exit(f"tidy_cache: {name} is not in {build_dir}'s compile "
                     "commands")
        entries.append(entry)
    jobs = int(os.environ.get("TRIMO_JOBS", "2"))
    with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
        keys = pool.map(lambda e: key(e, tool_version, config), entries)
        for k, entry in zip(keys, entries):
            print(k, relative(entry["file"]))


if __name__ == "__main__":
    main(sys.argv[1:])
