#!/usr/bin/env python3
"""Issue 12's rule for the crates' module graph: no module imports from a module that
imports it.

Reads every `.rs` file under a crate's `src/` (the crate root `lib.rs` / `main.rs`
excepted: it only declares and re-exports), collects the modules each one names (`use
crate::..`, `use super::..`, `use self::..`, inline `crate::` / `super::` paths, and a
parent's paths into its own children such as `pub use field::X`), and fails when two
modules name each other. A path names the longest module prefix it has; items defined in
a module are attributed to that module. Unit-test modules (`#[cfg(test)] mod tests`) and
comments are ignored.

usage: scripts/module_cycles.py [-v] [CRATE_SRC ...]   (default: every crates/*/src)
Exit status 1 with the pairs when there is a cycle, else 0.
"""
import glob
import itertools
import os
import re
import sys


def modules(root):
    files = {}
    for dirpath, _, names in os.walk(root):
        for name in names:
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, root)
            if not name.endswith(".rs") or rel in ("lib.rs", "main.rs"):
                continue
            parts = rel[:-3].split(os.sep)
            if parts[-1] == "mod":
                parts = parts[:-1]
            files["::".join(parts)] = path
    return files


def resolve(files, cur, path):
    segs = path.split("::")
    if segs[0] == "crate":
        base, segs = [], segs[1:]
    elif segs[0] in ("super", "self"):
        base = cur.split("::")
        if segs[0] == "super":
            base = base[:-1]
        segs = segs[1:]
        while segs and segs[0] == "super":
            base, segs = base[:-1], segs[1:]
    else:
        return None
    best = None
    for k in range(len(segs) + 1):
        cand = "::".join(base + segs[:k])
        if cand in files:
            best = cand
    return best


def dependencies(files):
    deps = {}
    for mod, path in files.items():
        text = open(path, encoding="utf-8").read()
        text = re.sub(r"#\[cfg\(test\)\]\s*(?:#\[[^\]]*\]\s*)*mod tests \{.*", "", text, flags=re.S)
        text = re.sub(r"//[^\n]*", "", text)
        found = set()
        for u in re.finditer(r"\buse\s+((?:crate|super|self)(?:::\w+)*)(::\{([^;]*)\})?\s*;", text, re.S):
            head = u.group(1)
            if u.group(3):
                for item in u.group(3).split(","):
                    item = item.strip().split(" ")[0]
                    if item:
                        r = resolve(files, mod, head + "::" + re.sub(r"::\{.*", "", item))
                        if r:
                            found.add(r)
            r = resolve(files, mod, head)
            if r:
                found.add(r)
        for p in re.finditer(r"\b((?:crate|super)(?:::\w+)+)", text):
            r = resolve(files, mod, p.group(1))
            if r:
                found.add(r)
        for p in re.finditer(r"(?<![\w:])(\w+)::", text):
            cand = (mod + "::" if mod else "") + p.group(1)
            if cand in files:
                found.add(cand)
        found.discard(mod)
        deps[mod] = found
    return deps


def main(argv):
    verbose = "-v" in argv
    roots = [a for a in argv if a != "-v"] or sorted(glob.glob("crates/*/src"))
    bad = 0
    for root in roots:
        deps = dependencies(modules(root))
        pairs = [(a, b) for a, b in itertools.combinations(sorted(deps), 2) if b in deps[a] and a in deps[b]]
        if verbose:
            for m in sorted(deps):
                print(f"{root}: {m or '<root>'} -> {', '.join(sorted(deps[m]))}")
        for a, b in pairs:
            print(f"{root}: {a} <-> {b} import each other")
        bad += len(pairs)
        print(f"{root}: {len(deps)} modules, {len(pairs)} import cycles")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
