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
    long = [r for r in rows if r[0] > a.max_lines]
    for length, path, line, name in long:
        print(f"function_length_check: {path}:{line}: {name} is {length} lines "
              f"(at most {a.max_lines}): split it into named steps")
    if long:
        return 1
    longest = rows[0] if rows else (0, "-", 0, "-")
    print(f"function_length_check: {len(rows)} functions in {', '.join(DIRS)}, none over "
          f"{a.max_lines} lines (longest: {longest[3]}, {longest[1]}:{longest[2]}, "
          f"{longest[0]} lines)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
