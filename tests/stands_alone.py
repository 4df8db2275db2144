#!/usr/bin/python3
"""The repository stands alone: no file in it cites a path that is not in it.

    tests/stands_alone.py SOURCE_DIR

Every tracked text file (sources, tests, scripts, documents) is read for citations:
- any mention of a document by file name (`firmware.md`, `docs/pc_link.md#timing`,
  `../README.md`) must name a file of the repository, relative to the citing file, to the
  repository's top or to docs/;
- any path that starts with one of the repository's own top-level folders (`src/...`,
  `include/baleka/...`, `docs/...`, `scenarios/...`) must exist (a `*` matches as a glob; a
  placeholder such as `<name>` or `NAME` ends the part that is checked);
- a Markdown link `[text](target#anchor)` must name a file relative to the linking document,
  and its anchor a heading of the target (GitHub's rule for heading anchors);
- a document is cited by a heading (`file.md#anchor`), not by a section number, which its
  pages do not have;
- nothing may point at a folder beside the repository (`../anything`) or at a
  path on a developer's machine (`/work/...`, `/home/...`).
A document the tool writes (compare.md or predict.md, in an output folder) is output, not a
citation. One file is exempt from the second and third rules: .ci/run hands test data from beside the
repository to the tests through environment variables (BALEKA_FIRMWARE_DIR).
Exit 1 listing every bad citation as file:line: citation: why.
"""
import fnmatch
import os
import re
import subprocess
import sys

TEXT = re.compile(r"\.(md|txt|cpp|hpp|h|c|cmake|sh|py|yaml|yml|in|dict|supp|xml|json)$|"
                  r"(^|/)(CMakeLists\.txt|run|LICENSE|\.gitignore|\.clang-format)$")
# Data, not prose: fuzz inputs, recorded sessions, and the faults the checks' own test plants.
SKIP = re.compile(r"^(fuzz/(corpus|regressions)/|tests/data/.*\.(csv|bin)$|calibrations/data/|"
                  r"tests/docs_checks_can_fail\.py$|tests/stands_alone\.py$)")
DOC = re.compile(r"(?<![\w/.$-])((?:\.\./|\./)*(?:[\w.-]+/)*[\w-][\w.-]*\.md)(?![\w/-])")
MACHINE = re.compile(r"(?<![\w.-])/(?:work|home|Users|mnt/c)/[\w.-]+")
BESIDE = re.compile(r"(?<![\w.])\.\./(?:\.\./)*shared\b|(?<![\w./-])shared/[\w-]+\.md")
NUMBERED = re.compile(r"([\w.-]+\.md),?\s+(?:sec\.|section)\s*\d")
LINK = re.compile(r"\]\(([^)\s]+)\)")
# Documents baleka writes into its results: named, never cited.
WRITTEN = {"compare.md", "predict.md"}
PLACEHOLDER = re.compile(r"<[^>]*>|\{[^}]*\}|\$|(?<![\w-])[A-Z][A-Z_]+(?![\w-])")


def tracked(src):
    try:
        out = subprocess.run(["git", "-C", src, "ls-files"], capture_output=True, text=True,
                             check=True).stdout
        return out.splitlines()
    except (OSError, subprocess.CalledProcessError):
        files = []
        for top, dirs, names in os.walk(src):
            dirs[:] = [d for d in dirs if d != ".git" and not d.startswith("build")]
            files += [os.path.relpath(os.path.join(top, n), src) for n in names]
        return files


def top_folders(src, files):
    return sorted({f.split("/", 1)[0] for f in files if "/" in f})


def exists(src, files, rel):
    """rel (repository-relative, possibly with globs) names a tracked file or folder."""
    rel = rel.rstrip("/")
    if "*" in rel or "?" in rel:
        return any(fnmatch.fnmatch(f, rel) or fnmatch.fnmatch(f, rel + "/*") for f in files)
    return os.path.exists(os.path.join(src, rel))


def doc_target(src, files, citing, name):
    name = name.split("#", 1)[0]
    here = os.path.dirname(citing)
    for base in (here, "", "docs"):
        rel = os.path.normpath(os.path.join(base, name))
        if not rel.startswith("..") and exists(src, files, rel):
            return True
    return False


def anchors(path):
    """GitHub's anchors of a Markdown file's headings."""
    out = set()
    for line in open(path, encoding="utf-8").read().splitlines():
        m = re.match(r"^#{1,6}\s+(.*?)\s*$", line)
        if m:
            slug = re.sub(r"[^\w\- ]", "", m.group(1).lower()).replace(" ", "-")
            out.add(slug)
    return out


def link_problem(src, citing, target):
    if re.match(r"^[a-z]+:", target):
        return None
    path, _, anchor = target.partition("#")
    full = os.path.normpath(os.path.join(src, os.path.dirname(citing), path)) if path else \
        os.path.join(src, citing)
    if not full.startswith(src + os.sep) or not os.path.exists(full):
        return "no such file, relative to the linking document"
    if anchor and full.endswith(".md") and anchor not in anchors(full):
        return f"{os.path.relpath(full, src)} has no heading #{anchor}"
    return None


def main():
    src = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    files = tracked(src)
    tops = [t for t in top_folders(src, files) if not t.startswith(".git")]
    top_path = re.compile(r"(?<![\w/.$-])((?:%s)/[\w./*<>{}$-]*)" %
                          "|".join(re.escape(t) for t in tops))
    bad = []
    for f in files:
        if not TEXT.search(f) or SKIP.search(f):
            continue
        try:
            text = open(os.path.join(src, f), encoding="utf-8").read()
        except (UnicodeDecodeError, OSError):
            continue
        ci = f == ".ci/run"
        for n, line in enumerate(text.splitlines(), 1):
            for m in NUMBERED.finditer(line):
                bad.append(f"{f}:{n}: {m.group(0)}: cite a heading (file.md#anchor), not a number")
            for m in DOC.finditer(line):
                if os.path.basename(m.group(1)) in WRITTEN:
                    continue
                if not doc_target(src, files, f, m.group(1)):
                    bad.append(f"{f}:{n}: {m.group(1)}: no such document in the repository")
            if f.endswith(".md"):
                for m in LINK.finditer(line):
                    why = link_problem(src, f, m.group(1))
                    if why:
                        bad.append(f"{f}:{n}: ({m.group(1)}): {why}")
            if ci:
                continue
            for m in BESIDE.finditer(line):
                bad.append(f"{f}:{n}: {m.group(0)}: points outside the repository")
            for m in MACHINE.finditer(line):
                bad.append(f"{f}:{n}: {m.group(0)}: a path on a machine, not in the repository")
            for m in top_path.finditer(line):
                path = m.group(1).rstrip(".,;:)")
                here = os.path.dirname(f)
                if exists(src, files, path) or (here and exists(src, files, os.path.join(here, path))):
                    continue
                cut = PLACEHOLDER.search(path)
                if cut:
                    path = path[:cut.start()]
                    path = path[:path.rfind("/") + 1] if "/" in path else path
                if path and not exists(src, files, path) and not (
                        here and exists(src, files, os.path.join(here, path))):
                    bad.append(f"{f}:{n}: {m.group(1)}: no such path in the repository")
    bad = list(dict.fromkeys(bad))
    for b in bad:
        print(b)
    if bad:
        print(f"stands-alone: {len(bad)} citation(s) of paths the repository does not have")
        return 1
    print(f"stands-alone: {len(files)} files, every cited path is in the repository")
    return 0


if __name__ == "__main__":
    sys.exit(main())
