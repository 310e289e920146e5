#!/usr/bin/python3
"""Checks that the code keeps the layering that docs/architecture.md's table states.

The table (columns layer, target, depends on, ..., LibTorch) is the one list of which layer
depends on which. This script holds three things to it:
  1. src/CMakeLists.txt: each layer's targets link exactly the targets of the layers its
     "depends on" cell names, and every source a target lists lies in src/<layer>/;
  2. every #include in src/<layer>/ and include/sacrwb/<layer>/: a header of another layer only
     when the table lets <layer> depend on it, directly or through the layers it depends on;
     a LibTorch header (torch/, ATen/, c10/) only in a layer whose LibTorch cell is "yes";
  3. the README's diagram ("How it is built"): one line a layer, its "depends on" the same.
Exit 0 when all agree, 1 listing every disagreement (file, line, what is wrong).

  /usr/bin/python3 scripts/layering_check.py [--root DIR]
"""
import argparse
import os
import re
import sys

TABLE_DOC = "docs/architecture.md"
CMAKE_FILE = "src/CMakeLists.txt"
README = "README.md"
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
TORCH_PREFIXES = ("torch/", "ATen/", "c10/")


def read_table(root):
    """{layer: {"targets": [...], "deps": [...], "torch": bool}} in the table's order."""
    path = os.path.join(root, TABLE_DOC)
    layers, columns = {}, None
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("|"):
                if columns and layers:
                    break  # the first table that has the columns is the one
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if columns is None:
                if cells[:3] == ["layer", "target", "depends on"] and "LibTorch" in cells:
                    columns = cells
                continue
            if set(line.strip()) <= set("|-: "):
                continue
            row = dict(zip(columns, cells))
            deps = [] if row["depends on"] in ("-", "") else [
                d.strip() for d in row["depends on"].split(",")]
            layers[row["layer"]] = {
                "targets": re.findall(r"`([^`]+)`", row["target"]),
                "deps": deps,
                "torch": row["LibTorch"].startswith("yes"),
            }
    if not layers:
        sys.exit(f"layering_check: no table with columns layer | target | depends on | ... | "
                 f"LibTorch in {TABLE_DOC}")
    return layers


def check_table(layers):
    problems, seen = [], []
    for name, layer in layers.items():
        for dep in layer["deps"]:
            if dep not in layers:
                problems.append(f"{TABLE_DOC}: {name} depends on {dep}, which is no layer")
            elif dep not in seen:
                problems.append(f"{TABLE_DOC}: {name} depends on {dep}, which is not above it")
        seen.append(name)
    return problems


def reachable(layers, name):
    """The layers `name` may use: itself and everything its dependencies reach."""
    out, todo = set(), [name]
    while todo:
        n = todo.pop()
        if n in out or n not in layers:
            continue
        out.add(n)
        todo.extend(layers[n]["deps"])
    return out


def cmake_calls(text, command):
    """(first argument, other arguments, line) of every `command(...)` in a CMake file."""
    text = re.sub(r"#[^\n]*", "", text)
    for m in re.finditer(r"\b" + command + r"\s*\(([^)]*)\)", text):
        args = m.group(1).split()
        if args:
            yield args[0], args[1:], text.count("\n", 0, m.start()) + 1


def check_cmake(root, layers):
    problems = []
    with open(os.path.join(root, CMAKE_FILE), encoding="utf-8") as f:
        text = f.read()
    # sacrwb::x and its plain name sacrwb_x both name a target; `sacrwb` is the executable.
    owner = {}
    for name, layer in layers.items():
        for target in layer["targets"]:
            owner[target] = name
            owner[target.replace("::", "_")] = name
    linked = {name: set() for name in layers}
    for target, args, line in cmake_calls(text, "target_link_libraries"):
        if target not in owner:
            continue
        layer = owner[target]
        for arg in args:
            if arg.startswith("sacrwb::") or (arg.startswith("sacrwb_") and arg in owner):
                if arg not in owner:
                    problems.append(f"{CMAKE_FILE}:{line}: {target} links {arg}, a target the "
                                    f"table in {TABLE_DOC} does not list")
                elif owner[arg] != layer:
                    linked[layer].add(owner[arg])
    for name, layer in layers.items():
        want = set(layer["deps"])
        for extra in sorted(linked[name] - want):
            problems.append(f"{CMAKE_FILE}: {name} links {extra}, which the table in {TABLE_DOC} "
                            f"does not list among its dependencies")
        for missing in sorted(want - linked[name]):
            problems.append(f"{CMAKE_FILE}: {name} does not link {missing}, which the table in "
                            f"{TABLE_DOC} lists among its dependencies")
    for command in ("add_library", "add_executable", "target_sources"):
        for target, args, line in cmake_calls(text, command):
            if target not in owner:
                continue
            for arg in args:
                if arg.endswith(".cpp") and "/" in arg and not arg.startswith("$"):
                    if arg.split("/")[0] != owner[target]:
                        problems.append(f"{CMAKE_FILE}:{line}: {target} ({owner[target]}) "
                                        f"builds {arg}, which lies outside src/{owner[target]}/")
    return problems


def layer_files(root, name):
    for base in (os.path.join(root, "src", name), os.path.join(root, "include", "sacrwb", name)):
        for dirpath, _, files in os.walk(base):
            for f in sorted(files):
                if f.endswith((".h", ".cpp", ".h.in")):
                    yield os.path.join(dirpath, f)


def check_includes(root, layers):
    problems, count = [], 0
    for name, layer in layers.items():
        allowed = reachable(layers, name)
        for path in layer_files(root, name):
            rel = os.path.relpath(path, root)
            with open(path, encoding="utf-8") as f:
                for n, line in enumerate(f, 1):
                    m = INCLUDE_RE.match(line)
                    if not m:
                        continue
                    count += 1
                    inc = m.group(1)
                    parts = inc.split("/")
                    if parts[0] == "sacrwb" and len(parts) > 2:
                        used = parts[1]
                    elif len(parts) > 1 and parts[0] in layers:
                        used = parts[0]  # a private header of src/<layer>/
                    else:
                        used = None
                    if used is not None and used not in allowed:
                        problems.append(f"{rel}:{n}: {name} includes {inc}, but {name} does not "
                                        f"depend on {used} ({TABLE_DOC})")
                    if inc.startswith(TORCH_PREFIXES) and not layer["torch"]:
                        problems.append(f"{rel}:{n}: {name} includes {inc}, but {name} is a "
                                        f"torch-free layer ({TABLE_DOC})")
    return problems, count


def check_readme(root, layers):
    """The README's diagram: the code block after "## How it is built", headed `layer`."""
    problems = []
    with open(os.path.join(root, README), encoding="utf-8") as f:
        lines = f.read().splitlines()
    try:
        start = lines.index("## How it is built")
    except ValueError:
        return [f"{README}: no section '## How it is built'"]
    block, inside, first = [], False, None
    for n, line in enumerate(lines[start:], start + 1):
        if line.startswith("```"):
            if inside:
                break
            inside = True
            continue
        if inside:
            block.append((n, line))
    if not block or not block[0][1].startswith("layer"):
        return [f"{README}:{start + 1}: the diagram under 'How it is built' is not a block headed "
                f"'layer  depends on  holds'"]
    header = block[0][1]
    dep_col, holds_col = header.index("depends on"), header.index("holds")
    shown = {}
    for n, line in block[1:]:
        name = line[:dep_col].strip()
        cell = line[dep_col:holds_col].strip()
        deps = [] if cell in ("-", "") else [d.strip() for d in cell.split(",")]
        shown[name] = (n, deps)
        if name not in layers:
            problems.append(f"{README}:{n}: the diagram shows {name!r}, which is no layer in "
                            f"{TABLE_DOC}")
        elif set(deps) != set(layers[name]["deps"]):
            problems.append(f"{README}:{n}: the diagram has {name} depend on "
                            f"{', '.join(deps) or '-'}; {TABLE_DOC} says "
                            f"{', '.join(layers[name]['deps']) or '-'}")
    for name in layers:
        if name not in shown:
            problems.append(f"{README}: the diagram leaves out the layer {name}")
    order = [name for name in shown if name in layers]
    for i, name in enumerate(order):
        for dep in layers[name]["deps"]:
            if dep in order and order.index(dep) < i:
                problems.append(f"{README}:{shown[name][0]}: the diagram lists {dep} above "
                                f"{name}, which depends on it (dependencies go below)")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    a = ap.parse_args()
    layers = read_table(a.root)
    problems = check_table(layers)
    problems += check_cmake(a.root, layers)
    include_problems, includes = check_includes(a.root, layers)
    problems += include_problems
    problems += check_readme(a.root, layers)
    for p in problems:
        print("layering_check: " + p)
    if problems:
        print(f"layering_check: {len(problems)} disagreement(s) with the table in {TABLE_DOC}")
        return 1
    print(f"layering_check: {len(layers)} layers, {includes} includes, {CMAKE_FILE} and "
          f"{README}'s diagram agree with {TABLE_DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
