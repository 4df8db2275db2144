#!/usr/bin/python3
"""Every `baleka ...` line in the code blocks of README.md and docs/*.md still works.

    tests/docs_commands.py BALEKA_CLI SOURCE_DIR

For each such line (also as `build/baleka` or `./build/baleka`, a trailing `# comment` aside):
the verb's `--help` must exit 0, and every option the line uses must appear in that help;
every file the line names that should be in the repository must exist; and the scenarios of a
`run`, `check`, `validate`, `view` or `serve` line, with the line's `--set` options, and the
file of a `sweep` line must pass `baleka validate`. So a renamed verb, option, key or file
fails here. Exit 1 listing each line that does not, as file:line: the line: why.
"""
import glob
import os
import re
import shlex
import subprocess
import sys

PROGRAM = re.compile(r"^(?:\$ )?(?:\./)?(?:build/)?baleka(?:\s|$)")
VALIDATED = {"run", "check", "validate", "view", "serve"}


def code_lines(path):
    """(line number, text) of the lines inside ``` blocks that are not Python, YAML or C++."""
    out, fence = [], None
    for n, line in enumerate(open(path, encoding="utf-8").read().splitlines(), 1):
        m = re.match(r"^\s*```(\w*)", line)
        if m:
            fence = None if fence is not None else m.group(1)
            continue
        if fence is not None and fence in ("", "sh", "bash", "shell", "console"):
            out.append((n, line.strip()))
    return out


def run(cmd, cwd):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)


def check_line(cli, src, text, helps):
    words = shlex.split(text, comments=True)
    if words and words[0] == "$":
        words = words[1:]
    args = words[1:]
    if not args or args[0] in ("--help", "-h", "--version"):
        r = run([cli] + (args[:1] or ["--help"]), src)
        return None if r.returncode == 0 else f"exits {r.returncode}"
    verb = args[0]
    if verb not in helps:
        r = run([cli, verb, "--help"], src)
        helps[verb] = r.stdout if r.returncode == 0 else None
    if helps[verb] is None:
        return f"`baleka {verb} --help` fails: no such verb?"
    for a in args[1:]:
        if a.startswith("--"):
            opt = a.split("=", 1)[0]
            if not re.search(r"(?<![\w-])" + re.escape(opt) + r"(?![\w-])", helps[verb]):
                return f"{opt} is not an option of `baleka {verb}` (not in its --help)"
    # Files the line names that belong to the repository.
    positional, sets, i = [], [], 1
    while i < len(args):
        a = args[i]
        if a == "--set" and i + 1 < len(args):
            sets += ["--set", args[i + 1]]
            i += 2
            continue
        if a.startswith("--"):
            takes_value = a in ("--out", "--jobs", "--speed", "--tcp", "--script", "--size",
                                "--shard", "--shards", "--ready-file", "--replay")
            i += 2 if takes_value and "=" not in a else 1
            if a == "--screenshot":
                i += 1
            continue
        positional.append(a)
        i += 1
    if verb == "sweep" and positional[:1] == ["merge"]:
        return None
    if verb == "compare":  # result directories, which a run makes
        return None
    if verb == "sil":  # its argument is a user's firmware tree, outside the repository
        return None
    if verb == "log":  # its argument is the robot's serial port, outside the repository
        return None
    # A firmware tree given to a scenario: the rig's (BALEKA_FIRMWARE_DIR) when there is one,
    # else the line is checked no further.
    for k, v in enumerate(sets):
        if v.startswith("firmware.source="):
            tree = os.environ.get("BALEKA_FIRMWARE_DIR")
            if not tree:
                return None
            sets[k] = "firmware.source=" + tree
    files = []
    for p in positional:
        if p.endswith((".yaml", ".yml", ".csv", ".txt")) or "/" in p:
            matches = sorted(glob.glob(os.path.join(src, p)))
            if not matches:
                return f"{p}: no such file in the repository"
            files += [os.path.relpath(m, src) for m in matches]
    if verb in VALIDATED or verb == "sweep":
        scen = [f for f in files if f.endswith((".yaml", ".yml"))]
        if scen:
            r = run([cli, "validate", *scen, *sets], src)
            if r.returncode != 0:
                return "baleka validate: " + (r.stderr.strip().splitlines() or ["?"])[-1]
    return None


def main():
    cli, src = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    docs = [os.path.join(src, "README.md")] + sorted(glob.glob(os.path.join(src, "docs", "*.md")))
    bad, seen, helps = [], 0, {}
    for d in docs:
        for n, text in code_lines(d):
            if not PROGRAM.match(text):
                continue
            seen += 1
            why = check_line(cli, src, text, helps)
            if why:
                bad.append(f"{os.path.relpath(d, src)}:{n}: {text}: {why}")
    for b in bad:
        print(b)
    if seen == 0:
        print("docs-commands: no `baleka` lines found in the documents' code blocks")
        return 1
    if bad:
        print(f"docs-commands: {len(bad)} of {seen} documented command lines do not work")
        return 1
    print(f"docs-commands: all {seen} documented `baleka` command lines check out")
    return 0


if __name__ == "__main__":
    sys.exit(main())
