#!/usr/bin/env python3
"""Checks issue 9's size rule: a libdda or tools source file over 500 lines says in its opening
comment why it is one concept (the comment must contain the words "one concept"), or is split.
Usage: check_file_sizes.py [REPO]   (exit 0 = clean, 1 = one line per file that breaks the rule).
"""
import pathlib
import sys

LIMIT = 500


def opening_comment(lines):
    out = []
    for line in lines:
        s = line.strip()
        if s.startswith("//") or s.startswith("#pragma"):
            out.append(s)
        else:
            break
    return " ".join(out).lower()


def main() -> int:
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    bad = []
    for d in ("libdda", "tools"):
        for p in sorted((repo / d).rglob("*")):
            if p.suffix not in (".h", ".cpp") or not p.is_file():
                continue
            lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
            if len(lines) > LIMIT and "one concept" not in opening_comment(lines):
                bad.append(f"{p.relative_to(repo)}: {len(lines)} lines and no opening comment saying why it is one concept: split it or say why")
    for b in bad:
        print(b)
    if bad:
        return 1
    print(f"check_file_sizes: every source file over {LIMIT} lines says why it is one concept")
    return 0


if __name__ == "__main__":
    sys.exit(main())
