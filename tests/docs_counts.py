#!/usr/bin/python3
"""What the documents count and list is what the repository has and the tool gives.

    tests/docs_counts.py BALEKA_CLI SOURCE_DIR WORK_DIR

- README.md stays under 250 lines, opens with its two commands (main job, tests) as its first
  code block, has a Contents list, and links every page of docs/ from it.
- The Dependencies table of README.md names exactly the packages the scripts install (their
  PKGS lists).
- The scenario table of docs/cli.md names every scenario of scenarios/, and no other.
- The fault table of docs/reliability.md has a row for every fault scenario, and each of its
  numbers is what a run of that scenario gives today (summary.json), so no count is typed.
Exit 1 listing each mismatch.
"""
import glob
import json
import os
import re
import subprocess
import sys


def table_rows(text, header_start):
    """The rows (lists of cells) of the Markdown table whose header starts with header_start."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("| " + header_start):
            rows = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                rows.append([c.strip() for c in row.strip().strip("|").split("|")])
            header = [c.strip() for c in line.strip().strip("|").split("|")]
            return header, rows
    return None, []


def listed_packages(script):
    text = open(script, encoding="utf-8").read()
    m = re.search(r"^\s*PKGS=\((.*?)\)", text, re.S | re.M)
    return [w for line in m.group(1).splitlines() for w in line.split("#", 1)[0].split()] if m else []


def expand_names(cell):
    """`spring_damper_ks100/200/300` -> its three names; `a, b` -> both."""
    names = []
    for part in cell.replace("`", "").split(","):
        part = part.strip()
        if "/" in part:
            first, *rest = part.split("/")
            m = re.match(r"^(.*?)(\d+)$", first)
            names.append(first)
            names += [m.group(1) + r for r in rest] if m else rest
        elif part:
            names.append(part)
    return names


def check_readme(src, bad):
    text = open(os.path.join(src, "README.md"), encoding="utf-8").read()
    lines = text.splitlines()
    if len(lines) >= 250:
        bad.append(f"README.md: {len(lines)} lines, not under 250")
    block = re.search(r"```\w*\n(.*?)```", text, re.S)
    cmds = [l.strip() for l in block.group(1).splitlines() if l.strip()] if block else []
    if cmds != ["scripts/main.sh", "scripts/test.sh"]:
        bad.append(f"README.md: its first code block is {cmds}, not the two commands")
    if "\n## Contents\n" not in text:
        bad.append("README.md: no Contents section")
    linked = set(re.findall(r"\]\((docs/[\w.-]+\.md)[)#]", text))
    for page in sorted(glob.glob(os.path.join(src, "docs", "*.md"))):
        rel = os.path.relpath(page, src)
        if rel not in linked:
            bad.append(f"README.md: does not link {rel}")
    _, rows = table_rows(text, "package")
    documented = {p.strip() for r in rows for p in r[0].split(",")}
    documented = {re.sub(r"\s.*", "", p) for p in documented}
    scripts = sorted(glob.glob(os.path.join(src, "scripts", "*.sh")))
    installed = {p for s in scripts for p in listed_packages(s)}
    for p in sorted(installed - documented):
        bad.append(f"README.md: the Dependencies table does not say what {p} is for")
    for p in sorted(documented - installed):
        bad.append(f"README.md: the Dependencies table names {p}, which no script installs")


def check_scenarios(src, bad):
    text = open(os.path.join(src, "docs", "cli.md"), encoding="utf-8").read()
    _, rows = table_rows(text, "file")
    listed = {n for r in rows for n in expand_names(r[0])}
    files = {os.path.basename(f)[:-5] for f in glob.glob(os.path.join(src, "scenarios", "*.yaml"))}
    for f in sorted(files - listed):
        bad.append(f"docs/cli.md: the scenario table does not list scenarios/{f}.yaml")
    for f in sorted(listed - files):
        bad.append(f"docs/cli.md: the scenario table lists {f}, which scenarios/ does not have")


COLUMNS = {"CRC errors": "crc_errors", "missing replies": "missing_replies",
           "dropped requests": "dropped_requests", "skipped cycles": "skipped_cycles",
           "drive faults": "drive_faults", "max current (A)": "max_current_a",
           "apex (m)": "apex_height_m"}


def check_faults(cli, src, work, bad):
    text = open(os.path.join(src, "docs", "reliability.md"), encoding="utf-8").read()
    header, rows = table_rows(text, "scenario")
    if not rows:
        bad.append("docs/reliability.md: no fault table")
        return
    by_name = {}
    for f in glob.glob(os.path.join(src, "scenarios", "faults", "*.yaml")):
        m = re.search(r"^name:\s*(\S+)", open(f, encoding="utf-8").read(), re.M)
        if m and m.group(1).startswith("fault_"):
            by_name[m.group(1)] = f
    table = {r[0]: r for r in rows}
    for name in sorted(set(by_name) - set(table)):
        bad.append(f"docs/reliability.md: the fault table has no row for {name}")
    for name, row in sorted(table.items()):
        if name not in by_name:
            bad.append(f"docs/reliability.md: the fault table's {name} is no fault scenario")
            continue
        out = os.path.join(work, name)
        r = subprocess.run([cli, "run", by_name[name], "--out", out], capture_output=True,
                           text=True)
        if r.returncode not in (0, 5):
            bad.append(f"{name}: baleka run exited {r.returncode}: {r.stderr.strip()[-200:]}")
            continue
        metrics = json.load(open(os.path.join(out, "summary.json")))["metrics"]
        for col, cell in zip(header, row):
            key = COLUMNS.get(col)
            if key is None:
                continue
            value = metrics.get(key)
            if cell == "-":
                ok = value is None
            else:
                decimals = len(cell.split(".")[1]) if "." in cell else 0
                ok = value is not None and f"{value:.{decimals}f}" == cell
            if not ok:
                bad.append(f"docs/reliability.md: {name}: {col} says {cell}, the run gives {value}")


def main():
    cli, src, work = (os.path.abspath(a) for a in sys.argv[1:4])
    os.makedirs(work, exist_ok=True)
    bad = []
    check_readme(src, bad)
    check_scenarios(src, bad)
    check_faults(cli, src, work, bad)
    for b in bad:
        print(b)
    if bad:
        print(f"docs-counts: {len(bad)} mismatch(es)")
        return 1
    print("docs-counts: the documents' lists and counts are the repository's and the tool's")
    return 0


if __name__ == "__main__":
    sys.exit(main())
