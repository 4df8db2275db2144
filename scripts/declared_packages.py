#!/usr/bin/python3
"""Every system file a build reads comes from a package that a fresh machine gets.

    scripts/declared_packages.py BUILD_DIR [--setup SCRIPT] [--also SCRIPT]...

The files: every header in the build's dependency files (*.d, written by the compiler) and
every shared library that `ldd` finds for the build's executables and modules, outside the
source tree and the build tree. Each is mapped to its Debian package with one `dpkg -S` call
(a library under /lib is also looked up under /usr/lib and the other way round, for merged-/usr
systems, and by the file its links resolve to).

A package is declared when it is in the PKGS=(...) list of the setup script (default
scripts/setup.sh) or of an --also script (scripts/fuzz.sh for build-fuzz/), or is a hard
dependency of one (Depends and Pre-Depends, followed recursively, taking the first of the
alternatives `A | B` as apt does), or comes with the base system a fresh root starts from
(the Essential packages and apt, and their hard dependencies).

Exit 0 when every file comes from a declared package; 1 naming each file whose package is not
declared, or that no package owns; 2 for bad usage.
"""
import argparse
import os
import re
import subprocess
import sys


def listed_packages(script):
    """The words of the PKGS=( ... ) array in a shell script."""
    text = open(script, encoding="utf-8").read()
    m = re.search(r"^\s*PKGS=\((.*?)\)", text, re.S | re.M)
    if not m:
        sys.exit(f"{script}: no PKGS=(...) list")
    words = []
    for line in m.group(1).splitlines():
        words += line.split("#", 1)[0].split()
    return words


def parse_relations(field):
    """Package names of a Depends field: the first of each group of alternatives `A | B`."""
    names = []
    for group in filter(None, (g.strip() for g in field.split(","))):
        first = group.split("|")[0].strip()
        names.append(re.split(r"[\s(\[:]", first, 1)[0])
    return names


def installed_relations():
    """{package: hard dependencies} and {virtual name: providers} of the installed packages."""
    out = subprocess.run(["dpkg-query", "-W", "-f",
                          "${Package}\t${Status}\t${Depends}, ${Pre-Depends}\t${Provides}\n"],
                         capture_output=True, text=True).stdout
    deps, provides = {}, {}
    for line in out.splitlines():
        pkg, status, dep, prov = (line.split("\t") + ["", "", ""])[:4]
        if not status.endswith(" installed"):
            continue
        deps[pkg] = parse_relations(dep)
        for v in parse_relations(prov):
            provides.setdefault(v, []).append(pkg)
    return deps, provides


def closure(roots):
    """The packages apt installs for `roots`, following hard dependencies only, as the installed
    packages declare them (those not installed here are asked of apt-cache, once per round)."""
    deps, provides = installed_relations()
    seen, todo = set(), set(roots)
    while todo:
        seen |= todo
        nxt, ask = set(), []
        for p in sorted(todo):
            if p in deps:
                nxt.update(deps[p])
            elif p in provides:
                nxt.update(provides[p])
            else:
                ask.append(p)
        if ask:
            out = subprocess.run(["apt-cache", "show", "--no-all-versions", *ask],
                                 capture_output=True, text=True).stdout
            for m in re.finditer(r"^(?:Pre-)?Depends: (.*)$", out, re.M):
                nxt.update(parse_relations(m.group(1)))
        todo = nxt - seen
    return seen


def base_system():
    """What a fresh root made by mmdebstrap --variant=apt has: Essential packages and apt."""
    out = subprocess.run(["dpkg-query", "-W", "-f", "${Package} ${Essential}\\n"],
                         capture_output=True, text=True).stdout
    return [p for p, e in (l.split(" ", 1) for l in out.splitlines() if " " in l) if e == "yes"] + ["apt"]


def depfile_paths(build):
    found, paths = 0, set()
    for top, _dirs, files in os.walk(build):
        for f in files:
            if f.endswith(".d"):
                found += 1
                text = open(os.path.join(top, f), encoding="utf-8", errors="replace").read()
                for tok in text.replace("\\\n", " ").split():
                    if tok.startswith("/"):
                        paths.add(os.path.normpath(tok.rstrip(":")))
    return found, paths


def is_elf(path):
    try:
        with open(path, "rb") as f:
            return f.read(4) == b"\x7fELF"
    except OSError:
        return False


def ldd_paths(build):
    objs = []
    for top, _dirs, files in os.walk(build):
        for f in files:
            p = os.path.join(top, f)
            if (".so" in f or os.access(p, os.X_OK)) and not os.path.islink(p) and is_elf(p):
                objs.append(p)
    paths = set()
    for i in range(0, len(objs), 64):
        out = subprocess.run(["ldd", *objs[i:i + 64]], capture_output=True, text=True).stdout
        for m in re.finditer(r"(?:=> |^\s+)(/[^ ]+) \(0x", out, re.M):
            paths.add(os.path.normpath(m.group(1)))
    return len(objs), paths


def candidates(path):
    c = [path]
    if path.startswith("/usr/lib/"):
        c.append(path[4:])
    elif path.startswith("/lib"):
        c.append("/usr" + path)
    real = os.path.realpath(path)
    if real not in c:
        c.append(real)
        if real.startswith("/usr/lib/"):
            c.append(real[4:])
        elif real.startswith("/lib"):
            c.append("/usr" + real)
    return c


def owners(paths):
    """{path: package} for every path dpkg knows, from one dpkg -S call."""
    out = subprocess.run(["dpkg", "-S", *paths], capture_output=True, text=True).stdout
    own = {}
    for line in out.splitlines():
        if line.startswith("diversion "):
            continue
        pkgs, _, path = line.partition(": ")
        own[path] = pkgs.split(",")[0].strip().split(":")[0]
    return own


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build")
    ap.add_argument("--setup", default=None, help="the script whose PKGS list is checked")
    ap.add_argument("--also", action="append", default=[], help="another script's PKGS list")
    a = ap.parse_args()
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    setup = a.setup or os.path.join(src, "scripts", "setup.sh")
    build = os.path.abspath(a.build)
    if not os.path.isdir(build):
        print(f"declared-packages: {a.build}: no such build directory", file=sys.stderr)
        return 2

    ndep, files = depfile_paths(build)
    if ndep == 0:
        print(f"declared-packages: no dependency files (*.d) under {a.build}: build it first",
              file=sys.stderr)
        return 1
    nobj, libs = ldd_paths(build)
    files |= libs
    mine = (src + os.sep, build + os.sep)
    files = sorted(f for f in files if not f.startswith(mine) and os.path.exists(f))

    cand = {f: candidates(f) for f in files}
    own = owners(sorted({c for cs in cand.values() for c in cs}))
    declared = listed_packages(setup) + [p for s in a.also for p in listed_packages(s)]
    allowed = closure(declared + base_system())

    setup_name = os.path.relpath(setup, src) if setup.startswith(src + os.sep) else setup
    bad = []
    for f in files:
        pkg = next((own[c] for c in cand[f] if c in own), None)
        if pkg is None:
            bad.append(f"{f}: no package owns it")
        elif pkg not in allowed:
            bad.append(f"{f}: from {pkg}, which {setup_name} does not install"
                       " (not listed, nor a hard dependency of a listed package)")
    for b in bad:
        print(f"declared-packages: {b}")
    if bad:
        pk = sorted({b.split("from ")[1].split(",")[0] for b in bad if " from " in b})
        print(f"declared-packages: undeclared: {' '.join(pk) or '-'}; {len(bad)} of {len(files)} files")
        return 1
    print(f"declared-packages: all {len(files)} system files ({ndep} dependency files, {nobj} "
          f"binaries) come from declared packages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
