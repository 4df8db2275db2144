#!/usr/bin/python3
"""The document checks can fail: each is run on a small tree with the faults it must find.

    tests/docs_checks_can_fail.py BALEKA_CLI SOURCE_DIR WORK_DIR
"""
import os
import shutil
import subprocess
import sys


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def expect(cmd, must_say, failures):
    r = subprocess.run(cmd, capture_output=True, text=True)
    out = r.stdout + r.stderr
    if r.returncode != 1:
        failures.append(f"{' '.join(cmd)}: exit {r.returncode}, expected 1\n{out}")
    for s in must_say:
        if s not in out:
            failures.append(f"{' '.join(cmd)}: does not report '{s}'\n{out}")


# The folder beside the repository that the planted citation names, spelt in two parts so
# that this file, which must name it, does not itself point there.
BESIDE = ".." + "/" + "shared"


def main():
    cli, src, work = (os.path.abspath(a) for a in sys.argv[1:4])
    shutil.rmtree(work, ignore_errors=True)
    tree = os.path.join(work, "tree")
    write(tree, "docs/real.md", "# Real\n\n## A heading\n")
    write(tree, "src/a.cpp", f"// see {BESIDE}/pc_link.md sec. 4 and amc_protocol.md\n"
                             "// and docs/real.md, which exists, and docs/gone.md, which does not\n"
                             "// and src/missing/x.hpp, and /work/main/src/a.cpp\n")
    write(tree, "README.md", "# t\n\n[ok](docs/real.md#a-heading) [bad](docs/real.md#nope) "
                             "[gone](docs/nothing.md)\n")
    subprocess.run(["git", "init", "-q", tree], check=True)
    subprocess.run(["git", "-C", tree, "add", "-A"], check=True)
    failures = []
    expect([os.path.join(src, "tests", "stands_alone.py"), tree],
           [f"src/a.cpp:1: {BESIDE}: points outside the repository",
            "src/a.cpp:1: pc_link.md sec. 4: cite a heading",
            "src/a.cpp:1: amc_protocol.md: no such document",
            "src/a.cpp:2: docs/gone.md: no such document",
            "src/a.cpp:3: src/missing/x.hpp: no such path",
            "src/a.cpp:3: /work/main: a path on a machine",
            "README.md:3: (docs/real.md#nope): docs/real.md has no heading #nope",
            "README.md:3: (docs/nothing.md): no such file"], failures)
    if "docs/real.md: no such" in subprocess.run(
            [os.path.join(src, "tests", "stands_alone.py"), tree],
            capture_output=True, text=True).stdout:
        failures.append("stands_alone flags docs/real.md, which exists")

    docs = os.path.join(work, "docs_tree")
    shutil.copytree(os.path.join(src, "scenarios"), os.path.join(docs, "scenarios"))
    write(docs, "README.md", "# t\n\n```\nbuild/baleka run scenarios/jump_table91.yaml --bogus\n"
                             "build/baleka frobnicate x\n"
                             "build/baleka check scenarios/nothere.yaml\n"
                             "build/baleka run scenarios/jump_table91.yaml --set drive.no_such_key=1\n"
                             "build/baleka run scenarios/jump_table91.yaml --out out/x\n```\n")
    expect([os.path.join(src, "tests", "docs_commands.py"), cli, docs],
           ["README.md:4: build/baleka run scenarios/jump_table91.yaml --bogus: --bogus is not an option",
            "README.md:5: build/baleka frobnicate x: `baleka frobnicate --help` fails",
            "README.md:6: build/baleka check scenarios/nothere.yaml: scenarios/nothere.yaml: no such file",
            "README.md:7: build/baleka run scenarios/jump_table91.yaml --set drive.no_such_key=1: baleka validate:",
            "4 of 5 documented command lines"], failures)
    for f in failures:
        print(f)
    print("docs-checks: " + ("FAILED" if failures else "each check finds the faults it must"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
