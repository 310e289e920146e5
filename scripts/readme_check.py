#!/usr/bin/python3
"""Checks that every shell command in the README's and the cookbook's code blocks still parses.

For each `sacrwb` command: the subcommand exists, every flag is one its --help lists, every
--set key is one `sacrwb config` (or `sacrwb config compare|ablation`) lists, and every file it
reads (--config, --run, --demand FILE.csv, report's inputs) exists in the repository or is
written by an earlier line (--out, --trace). `bash scripts/X.sh` names an existing script, and
the install lines (`cmake --install`, `cpack`, `pip install .`) have the form docs/install.md
gives.
Nothing is run but `--help` and `config`. Exit 0 when all parse, 1 listing every problem.

  /usr/bin/python3 scripts/readme_check.py [--binary build/src/sacrwb] [FILE.md ...]
"""
import argparse
import os
import re
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_FILES = ["README.md", "docs/cookbook.md"]
# Flags whose value is a file or directory the command reads.
READS = {"--config", "--run"}
# Flags whose value is a file or directory the command writes.
WRITES = {"--out", "--trace"}


def code_blocks(text):
    """The lines of every ```sh block, continuation lines joined, with their line numbers."""
    out, block, start = [], None, 0
    for n, line in enumerate(text.splitlines(), 1):
        if line.startswith("```"):
            if block is None and line.strip() in ("```sh", "```bash"):
                block = []
            elif block is not None:
                out.extend(block)
                block = None
            continue
        if block is None:
            continue
        if block and block[-1][1].endswith("\\"):
            block[-1] = (block[-1][0], block[-1][1][:-1] + " " + line.strip())
        else:
            block.append((n, line))
    return out


def strip_comment(line):
    """The line without a trailing # comment (outside quotes)."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].rstrip()
    return line.rstrip()


class Binary:
    def __init__(self, path):
        self.path = path
        self.help = {}
        self.keys = {}

    def run(self, args):
        r = subprocess.run([self.path] + args, capture_output=True, text=True, cwd=ROOT)
        return r.returncode, r.stdout + r.stderr

    def subcommands(self):
        if "" not in self.help:
            _, text = self.run(["--help"])
            part = text.split("Subcommands:", 1)[-1]
            self.help[""] = set(re.findall(r"^\s{2}([a-z][a-z-]*)\s", part, re.M))
        return self.help[""]

    def flags(self, words):
        key = " ".join(words)
        if key not in self.help:
            code, text = self.run(words + ["--help"])
            self.help[key] = (code, set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", text)),
                              set(re.findall(r"^\s{2}([a-z][a-z-]*)\s", text.split(
                                  "Subcommands:", 1)[-1], re.M)) if "Subcommands:" in text
                              else set())
        return self.help[key]

    def config_keys(self, kind):
        if kind not in self.keys:
            _, text = self.run(["config"] + ([kind] if kind else []))
            keys, section = set(), None
            for line in text.splitlines():
                m = re.match(r"^\[([\w.]+)\]", line)
                if m:
                    section = m.group(1)
                    continue
                m = re.match(r"^([\w]+)\s*=", line)
                if m and section:
                    keys.add(section + "." + m.group(1))
            self.keys[kind] = keys
        return self.keys[kind]


def check_sacrwb(binary, words, where, written, problems):
    subs = binary.subcommands()
    if not words or words[0] not in subs:
        problems.append(f"{where}: unknown subcommand {words[:1]} (known: {sorted(subs)})")
        return
    path = [words[0]]
    rest = words[1:]
    code, flags, nested = binary.flags(path)
    if nested and rest and not rest[0].startswith("-"):
        if rest[0] not in nested:
            problems.append(f"{where}: unknown '{words[0]} {rest[0]}' (known: {sorted(nested)})")
            return
        path.append(rest[0])
        rest = rest[1:]
        code, flags, _ = binary.flags(path)
    if path[0] == "launch" and "--" in rest:  # launch ... -- train ...
        cut = rest.index("--")
        check_sacrwb(binary, rest[cut + 1:], where, written, problems)
        rest = rest[:cut]
    kind = ""
    if path[0] in ("compare", "ablate"):
        kind = "compare" if path[0] == "compare" else "ablation"
    i = 0
    positional = []
    while i < len(rest):
        w = rest[i]
        if not w.startswith("--"):
            positional.append(w)
            i += 1
            continue
        flag, _, inline = w.partition("=")
        if flag not in flags:
            problems.append(f"{where}: '{' '.join(path)}' has no flag {flag}")
        value = inline or (rest[i + 1] if i + 1 < len(rest) and not rest[i + 1].startswith("--")
                           else None)
        if not inline and value is not None:
            i += 1
        i += 1
        if value is None:
            continue
        if flag == "--set":
            key = value.split("=", 1)[0]
            known = binary.config_keys(kind)
            if key not in known and key not in binary.config_keys(""):
                problems.append(f"{where}: --set {key}: no such config key")
        elif flag in READS or (flag == "--demand" and value.endswith(".csv")):
            if not exists(value, written):
                problems.append(f"{where}: {flag} {value}: no such file, and no line above "
                                f"writes it")
        elif flag in WRITES:
            written.add(os.path.normpath(value))
    if path[0] == "report":
        for p in positional:
            if not exists(p, written):
                problems.append(f"{where}: report {p}: no such directory, and no line above "
                                f"writes it")
    if path[0] == "config" and positional and positional[0] not in ("run", "compare",
                                                                   "ablation"):
        problems.append(f"{where}: config {positional[0]}: no such config file kind")


def exists(path, written):
    p = os.path.normpath(path)
    return os.path.exists(os.path.join(ROOT, p)) or p in written or any(
        p.startswith(w + os.sep) for w in written)


def check_install(words, where, problems):
    """The README's three ways to install (docs/install.md): `cmake --install build ...`,
    `(cd build && cpack)` and `/usr/bin/python3 -m venv ... && venv/bin/pip install ... .`."""
    line = " ".join(words)
    if words[0] == "cmake":
        if words[1:3] != ["--install", "build"]:
            problems.append(f"{where}: cmake: the README's cmake line is `cmake --install build`")
    elif words[0] == "(cd":
        package = os.path.join(ROOT, "cmake", "package.cmake")
        if words != ["(cd", "build", "&&", "cpack)"]:
            problems.append(f"{where}: expected `(cd build && cpack)`")
        elif not os.path.exists(package) or "include(CPack)" not in open(package).read():
            problems.append(f"{where}: cpack: cmake/package.cmake does not include CPack")
    elif words[1:3] == ["-m", "venv"]:
        if "--system-site-packages" not in words:
            problems.append(f"{where}: the venv needs --system-site-packages (Debian's numpy)")
        if "pip" in line and ("--no-build-isolation" not in words or words[-1] != "."):
            problems.append(f"{where}: pip install needs --no-build-isolation . (no index)")
        if not os.path.exists(os.path.join(ROOT, "pyproject.toml")):
            problems.append(f"{where}: pip install .: no pyproject.toml")
    else:
        problems.append(f"{where}: '{line}' is not a command this check knows")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "sacrwb"))
    ap.add_argument("files", nargs="*", default=DEFAULT_FILES)
    a = ap.parse_args()
    if not os.access(a.binary, os.X_OK):
        print(f"readme_check: no binary at {a.binary} (build first)", file=sys.stderr)
        return 2
    binary = Binary(a.binary)
    problems, commands = [], 0
    for f in a.files:
        written, var = set(), {}
        for n, raw in code_blocks(open(os.path.join(ROOT, f)).read()):
            line = strip_comment(raw).strip()
            if not line:
                continue
            where = f"{f}:{n}"
            m = re.match(r"^(\w+)=(\S+)$", line)
            if m:
                var[m.group(1)] = m.group(2)
                continue
            for name, value in var.items():
                line = line.replace("$" + name, value)
            try:
                words = shlex.split(line)
            except ValueError as e:
                problems.append(f"{where}: does not parse as a shell line ({e})")
                continue
            commands += 1
            if words[0] == "bash":
                if len(words) < 2 or not os.path.exists(os.path.join(ROOT, words[1])):
                    problems.append(f"{where}: bash {words[1:2]}: no such script")
            elif words[0] == "mkdir":
                written.update(os.path.normpath(w) for w in words[1:] if not w.startswith("-"))
            elif words[0] in ("cmake", "(cd", "/usr/bin/python3"):
                check_install(words, where, problems)
            elif os.path.basename(words[0]) == "sacrwb":
                if os.path.normpath(words[0]) != os.path.join("build", "src", "sacrwb"):
                    problems.append(f"{where}: {words[0]}: the binary is build/src/sacrwb")
                check_sacrwb(binary, words[1:], where, written, problems)
            else:
                problems.append(f"{where}: '{words[0]}' is not a command this check knows")
    for p in problems:
        print("readme_check: " + p)
    print(f"readme_check: {commands} commands in {', '.join(a.files)}: "
          f"{'all parse' if not problems else str(len(problems)) + ' problems'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
