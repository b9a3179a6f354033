#!/usr/bin/env python3
"""The architecture map stays true (ctest ArchitectureMap).

Fails, naming the file and where to add it, when
  * a file under core/, parallel/ or driver/ is not named in its folder's
    section of docs/architecture.md ("## `core/contact/`"), as a list item
    "- `name` — what it holds" (several names before the dash share a line);
  * a section names a file or folder that does not exist;
  * a folder under core/, parallel/ or driver/ is missing from the README's
    map (the code block under "## Architecture": a top folder at the start
    of a line, "core/", each subfolder indented two spaces more than its
    parent, "  contact/"),
    or the map lists a folder that does not exist.

Usage: architecture_map.py SOURCE_DIR. The file system is walked (not git's
index), so a new file fails the test before it is committed. Hidden files,
editor backups and __pycache__ are ignored.
"""
import os
import re
import sys

CHECKED = ("core", "parallel", "driver")
ARCH = "docs/architecture.md"


def ignored(name):
    return name.startswith(".") or name.endswith(("~", ".orig", ".rej", ".swp", ".pyc")) or name == "__pycache__"


def files_by_folder(root):
    """{'core/contact/': {'pair_forces.hpp', ...}} for every folder under CHECKED with files."""
    out = {}
    for top in CHECKED:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames[:] = sorted(d for d in dirnames if not ignored(d))
            rel = os.path.relpath(dirpath, root).replace(os.sep, "/") + "/"
            names = {f for f in filenames if not ignored(f)}
            if names:
                out[rel] = names
    return out


def architecture_sections(text):
    """{'core/contact/': ({'pair_forces.hpp', ...}, heading line number)} from docs/architecture.md."""
    sections, current = {}, None
    for number, line in enumerate(text.splitlines(), 1):
        m = re.match(r"^##\s+`?([^`\s]+/)`?\s*$", line)
        if m:
            current = m.group(1)
            sections[current] = (set(), number)
            continue
        if line.startswith("#"):
            current = None
        elif current is not None and line.startswith("- "):
            # "- `a.hpp`, `a.cpp` — what they hold": the names before the dash;
            # a line without one maps nothing (its backticks are description).
            if " — " in line:
                sections[current][0].update(re.findall(r"`([^`\s]+)`", line.split(" — ")[0]))
    return sections


def readme_folders(text):
    """Folders of the README's map ('core/', 'core/contact/', ...), with their line numbers."""
    m = re.search(r"^## Architecture\n.*?^```\n(.*?)^```", text, re.S | re.M)
    if not m:
        return None
    first = text[: m.start(1)].count("\n") + 1
    # Nesting by indentation, two spaces a level: "core/" then "  contact/".
    folders, parents = {}, []
    for k, line in enumerate(m.group(1).splitlines()):
        token = line.split()[0] if line.strip() else ""
        if not token.endswith("/"):
            continue  # a continuation line of a description
        depth = (len(line) - len(line.lstrip())) // 2
        parents = parents[:depth] + [token]
        folders["".join(parents)] = first + k
    return folders


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: architecture_map.py SOURCE_DIR")
    root = sys.argv[1]
    errors = []
    actual = files_by_folder(root)
    with open(os.path.join(root, ARCH), encoding="utf-8") as f:
        sections = architecture_sections(f.read())
    with open(os.path.join(root, "README.md"), encoding="utf-8") as f:
        readme = readme_folders(f.read())

    for folder in sorted(actual):
        if folder not in sections:
            errors.append(f"{folder} has no section in {ARCH}: add a heading '## `{folder}`' with one line per "
                          f"file ('- `name` — what it holds'), for {', '.join(sorted(actual[folder]))}")
            continue
        named, line = sections[folder]
        for name in sorted(actual[folder] - named):
            errors.append(f"{folder}{name} is not in the architecture map: add a line "
                          f"'- `{name}` — what it holds' to the section '## `{folder}`' of {ARCH} (line {line})")
    for folder, (named, line) in sorted(sections.items()):
        if not os.path.isdir(os.path.join(root, folder)):
            errors.append(f"{ARCH}:{line}: the section '{folder}' names a folder that does not exist: remove it")
            continue
        for name in sorted(named):
            if folder.split("/")[0] in CHECKED and not os.path.exists(os.path.join(root, folder, name)):
                errors.append(f"{ARCH}: the section '## `{folder}`' (line {line}) names `{name}`, which is not "
                              f"in {folder}: remove or rename its line")

    if readme is None:
        errors.append("README.md has no '## Architecture' section with a code block (the folder map)")
    else:
        for folder in sorted(actual):
            parts = folder.rstrip("/").split("/")
            for depth in range(1, len(parts) + 1):
                prefix = "/".join(parts[:depth]) + "/"
                if prefix not in readme:
                    parent = "/".join(parts[: depth - 1]) + "/"
                    where = (f"as a line '{prefix}  what it holds' at the start of a line" if depth == 1 else
                             f"below '{parent}', indented {2 * (depth - 1)} spaces, as "
                             f"'{parts[depth - 1]}/  what it holds'")
                    errors.append(f"{prefix} is not in README.md's architecture map: add it {where}")
        for folder, line in sorted(readme.items()):
            if not os.path.isdir(os.path.join(root, folder)):
                errors.append(f"README.md:{line}: the architecture map lists {folder}, which does not exist: "
                              "remove or rename it")

    errors = list(dict.fromkeys(errors))
    for e in errors:
        print(e)
    if errors:
        print(f"{len(errors)} problem(s); the map is README.md (folders) and {ARCH} (files)")
        return 1
    print(f"architecture map: {sum(len(v) for v in actual.values())} files in {len(actual)} folders, all mapped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
