#!/usr/bin/env python3
"""check_layers.py [ROOT]: every #include "..." in the product's C sources
must resolve inside the layers its directory may see (docs/architecture.md,
"Layers"):

    protocol/            protocol/
    firmware/            firmware/ protocol/
    firmware/port/...    firmware/port/ and its platforms, firmware/ protocol/
    sim/                 sim/ firmware/ protocol/
    host/                host/ sim/ firmware/ protocol/

The port layer (firmware/port/) is one layer: the byte-stream port includes
its platform's gt_arch.h (firmware/port/m68k or posix, whichever the build
puts on the path). A quoted include is looked up where the compiler would
look (the including file's own directory, then the directories its layer
may see); one that is found only in a directory the layer may not see, or
that climbs out with "..", is a violation. One that names no header of the
project (a user's optional gt_opts_local.h) is the compiler's business. System headers (<...>) are not checked. tests/ and
bench/ may include anything. Prints one line per violation (file:line:
what and why) and exits 1 if there is any, so `make test` fails.
"""
import os
import re
import sys

LAYERS = {
    "protocol": ["protocol"],
    "firmware": ["firmware", "protocol"],
    "sim": ["sim", "firmware", "protocol"],
    "host": ["host", "sim", "firmware", "protocol"],
}
PRODUCT_DIRS = ["protocol", "firmware", "sim", "host"]
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def allowed_dirs(reldir, every_dir):
    parts = reldir.split("/")
    if parts[0] == "firmware" and len(parts) >= 2 and parts[1] == "port":
        port = [d for d in every_dir if d == "firmware/port" or d.startswith("firmware/port/")]
        return port + ["firmware", "protocol"]
    return LAYERS[parts[0]]


def all_dirs(root):
    out = []
    for top in PRODUCT_DIRS:
        for dp, _, _ in os.walk(os.path.join(root, top)):
            out.append(os.path.relpath(dp, root))
    return out


def check(root):
    problems = []
    every_dir = all_dirs(root)
    for top in PRODUCT_DIRS:
        for dp, _, files in os.walk(os.path.join(root, top)):
            reldir = os.path.relpath(dp, root)
            allowed = allowed_dirs(reldir, every_dir)
            for f in sorted(files):
                if not f.endswith((".c", ".h", ".S")):
                    continue
                path = os.path.join(dp, f)
                with open(path, errors="replace") as fh:
                    for lineno, line in enumerate(fh, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        name = m.group(1)
                        rel = os.path.join(reldir, f) + ":%d" % lineno
                        if ".." in name.split("/") or name.startswith("/"):
                            problems.append('%s: #include "%s" climbs out of its directory' % (rel, name))
                            continue
                        search = [reldir] + allowed
                        if any(os.path.isfile(os.path.join(root, d, name)) for d in search):
                            continue
                        elsewhere = [d for d in every_dir if os.path.isfile(os.path.join(root, d, name))]
                        if elsewhere:
                            problems.append('%s: #include "%s" is in %s/, which %s/ may not see (it sees %s)'
                                            % (rel, name, elsewhere[0], reldir, ", ".join(d + "/" for d in allowed)))
    return problems


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    problems = check(root)
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
