#!/usr/bin/python3
"""Checks that no function in the orchestrating layers is longer than a limit.

The commands' orchestrators (src/experiment, src/cli, src/sumo) read as a list of named steps,
each a short function (docs/architecture.md, "Engineering conventions"). This script finds every
function definition in their .cpp and .h files, from the line of its name to its closing brace,
lambdas counted with the function they are in, and lists those over the limit.
Exit 0 when none is, 1 naming each (file:line, name, lines).

  /usr/bin/python3 scripts/function_length_check.py [--root DIR] [--max-lines 80] [--top N]
"""
import argparse
import os
import re
import sys

DIRS = ["src/experiment", "src/cli", "src/sumo"]
MAX_LINES = 80
# Orchestrators not yet split into named steps, with their length now: each may shrink but not
# grow, and leaves this list once it is within the limit (the check says so). A function not
# listed here is held to MAX_LINES.
NOT_YET_SPLIT = {
    ("src/experiment/ablate.cpp", "run_ablation"): 266,
    ("src/experiment/analyze.cpp", "analyze_risk_eval"): 217,
    ("src/experiment/compare.cpp", "run_compare"): 202,
}


def strip(text):
    """The text with comments, string and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + re.sub(r"[^\n]", " ", text[i + 1:j]) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(text):
    """(name, first line, last line) of every function defined in a C++ text."""
    s = strip(text)
    s = re.sub(r"^\s*#[^\n]*", lambda m: re.sub(r"[^\n]", " ", m.group(0)), s, flags=re.M)
    found, stack, last = [], [], 0  # stack: the kind of each open brace
    for i, c in enumerate(s):
        if c in ";{}" and c != "{":
            if c == "}" and stack:
                kind, name, line = stack.pop()
                if kind == "function":
                    found.append((name, line, s.count("\n", 0, i) + 1))
            last = i + 1
            continue
        if c != "{":
            continue
        head = s[last:i]
        last = i + 1
        in_code = any(k in ("function", "block") for k, _, _ in stack)
        words = head.strip()
        if in_code:
            stack.append(("block", "", 0))
        elif re.match(r"^(inline\s+)?namespace\b", words) or words.startswith('extern'):
            stack.append(("scope", "", 0))
        elif re.search(r"\b(class|struct|union|enum)\b", words) and "(" not in words.split("{")[0]:
            stack.append(("scope", "", 0))
        elif "(" in words and not re.search(r"=\s*$", words):
            m = re.search(r"([~\w:<>]+(?:operator\s*[^\s(]+)?)\s*\(", words)
            name = m.group(1) if m else "?"
            start = last - 1 - len(head) + (len(head) - len(head.lstrip()))
            stack.append(("function", name, s.count("\n", 0, start) + 1))
        else:
            stack.append(("block", "", 0))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--max-lines", type=int, default=MAX_LINES)
    ap.add_argument("--top", type=int, default=0, help="also print the N longest functions")
    a = ap.parse_args()
    rows = []
    for d in DIRS:
        for dirpath, _, files in os.walk(os.path.join(a.root, d)):
            for f in sorted(files):
                if not f.endswith((".cpp", ".h")):
                    continue
                path = os.path.join(dirpath, f)
                with open(path, encoding="utf-8") as fh:
                    text = fh.read()
                for name, first, last in functions(text):
                    rows.append((last - first + 1, os.path.relpath(path, a.root), first, name))
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    for length, path, line, name in rows[:a.top]:
        print(f"{length:5d}  {path}:{line}  {name}")
    problems, waiting, seen = [], 0, set()
    for length, path, line, name in rows:  # longest first: an overload's longest is the one
        known = NOT_YET_SPLIT.get((path, name)) if (path, name) not in seen else None
        seen.add((path, name))
        if known is not None and length <= a.max_lines:
            problems.append(f"{path}:{line}: {name} is {length} lines now: take it off "
                            f"NOT_YET_SPLIT in scripts/function_length_check.py")
        elif known is not None and length > known:
            problems.append(f"{path}:{line}: {name} grew to {length} lines (it was {known}, and "
                            f"it is to be split into named steps of at most {a.max_lines})")
        elif known is not None:
            waiting += 1
        elif length > a.max_lines:
            problems.append(f"{path}:{line}: {name} is {length} lines (at most {a.max_lines}): "
                            f"split it into named steps")
    found = {(path, name) for _, path, _, name in rows}
    for path, name in sorted(set(NOT_YET_SPLIT) - found):
        problems.append(f"{path}: no function {name} any more: take it off NOT_YET_SPLIT")
    for p in problems:
        print("function_length_check: " + p)
    if problems:
        return 1
    longest = next((r for r in rows if (r[1], r[3]) not in NOT_YET_SPLIT), (0, "-", 0, "-"))
    print(f"function_length_check: {len(rows)} functions in {', '.join(DIRS)}; {waiting} not yet "
          f"split, none longer than before; every other within {a.max_lines} lines (longest: "
          f"{longest[3]}, {longest[1]}:{longest[2]}, {longest[0]} lines)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
