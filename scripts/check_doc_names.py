#!/usr/bin/env python3
"""Checks that the names docs/ and README.md cite in backticks exist in the code.

A backticked token that looks like a code name -- `snake_case_name`, `name()` / `name(args)`,
`Type::member`, `CamelCase` of a C++ type -- must occur as a whole word somewhere in the sources
(libdda/, tools/, tests/, scripts/, fuzz/, bench/, verification/, pipelines/, Makefile.pipeline, Makefile.sweep,
CMakeLists.txt). Run-control keys and JSON fields pass because the parsers and writers spell them.
A cited name that does not exist is a stale doc: rename it, or cite what the code calls it.
Usage: check_doc_names.py [REPO]   (exit 0 = every name found, 1 = one line per missing name).
"""
import pathlib
import re
import sys

SOURCE_DIRS = ["libdda", "tools", "tests", "scripts", "fuzz", "bench", "verification", "pipelines", "cmake"]
SOURCE_FILES = ["Makefile.pipeline", "Makefile.sweep", "CMakeLists.txt"]
SUFFIXES = {".h", ".cpp", ".py", ".sh", ".mk", ".cmake", ".txt", ".ctl", ""}
TICKED = re.compile(r"`([^`\n]+)`")
CALL = re.compile(r"^(?:dda::)?([A-Za-z_][A-Za-z0-9_]*(?:::[A-Za-z_][A-Za-z0-9_]*)*)\(.*\)$")
SNAKE = re.compile(r"^[a-z][a-z0-9]*(?:_[a-z0-9]+)+$")
SCOPED = re.compile(r"^(?:dda::)?([A-Z][A-Za-z0-9]*(?:::[A-Za-z_][A-Za-z0-9_]*)+)$")
CAMEL = re.compile(r"^[A-Z][a-z0-9]+(?:[A-Z][a-z0-9]*)+$")
# Names of other programs' code that the docs cite on purpose, with where they come from.
EXTERNAL = {
    "DefaultMaterial": "assimp's AI_DEFAULT_MATERIAL_NAME",
    "DependencyNeverSatisfied": "Slurm's pending reason of a job whose afterok dependency failed",
    "MaxArraySize": "a slurm.conf parameter",
}


def cited_names(text: str):
    for m in TICKED.finditer(text):
        tok = m.group(1).strip()
        call = CALL.match(tok)
        if call:
            yield call.group(1)
        elif SCOPED.match(tok):
            yield SCOPED.match(tok).group(1)
        elif SNAKE.match(tok) or CAMEL.match(tok):
            yield tok


def main() -> int:
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    corpus = []
    for d in SOURCE_DIRS:
        for p in sorted((repo / d).rglob("*")) if (repo / d).is_dir() else []:
            if p.is_file() and p.suffix in SUFFIXES and p.stat().st_size < 2_000_000:
                corpus.append(p.read_text(encoding="utf-8", errors="replace"))
    for f in SOURCE_FILES:
        if (repo / f).is_file():
            corpus.append((repo / f).read_text(encoding="utf-8"))
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", "\n".join(corpus)))
    docs = sorted((repo / "docs").glob("*.md")) + [repo / "README.md"]
    missing = []
    for doc in docs:
        for n, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
            for name in cited_names(line):
                parts = name.split("::")
                if name not in EXTERNAL and not all(p in words for p in parts):
                    missing.append(f"{doc.relative_to(repo)}:{n}: `{name}` is cited but no source file has it")
    for m in missing:
        print(m)
    if missing:
        print(f"check_doc_names: {len(missing)} cited name(s) not in the code", file=sys.stderr)
        return 1
    print("check_doc_names: every name cited in docs/ and README.md exists in the code")
    return 0


if __name__ == "__main__":
    sys.exit(main())
