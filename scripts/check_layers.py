#!/usr/bin/env python3
"""Checks that libdda's folders include each other only downwards (README, "Layout").

Each folder of libdda/ has a layer; a file may include headers of its own folder and of folders
in lower layers only. Folders in the same layer must not include each other. An upward or
sideways include, a folder missing from the table, or a cycle fails the check with one line per
offending include (file:line). Usage: check_layers.py [REPO]   (exit 0 = clean, 1 = violations).
"""
import pathlib
import re
import sys

# Bottom to top. Keep in step with the README's layout section.
LAYERS = [
    ["util"],                       # errors, atomic output, text checks: no project includes
    ["geom"],                       # vectors, polyhedra and their geometry
    ["model"],                      # plain data of a scene: blocks, OBT grid and block, run control, DOF types
    ["assembly", "contact", "cut", "io"],  # DDA terms; contact detection; block cutting; file formats
    ["solve", "terrain"],           # the global system; terrain from DEM / OBJ and cut requests
    ["sim"],                        # the time step and the run's checks
    ["peaks"],                      # peak-intensity maps accumulated over every step of a run
    ["run", "post"],                # a whole run as a library call, checkpoints; results to rasters, vectors, plots, VTK
    ["sweep"],                      # hazard sweeps: sweep files, scenario tables and inputs, probability maps
]
LAYER_OF = {folder: i for i, row in enumerate(LAYERS) for folder in row}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/[^"]+"')


def check(repo: pathlib.Path) -> list:
    lib = repo / "libdda"
    problems = []
    folders = sorted(p.name for p in lib.iterdir() if p.is_dir())
    for folder in folders:
        if folder not in LAYER_OF:
            problems.append(f"libdda/{folder}/: folder has no layer in scripts/check_layers.py (add it to LAYERS and to the README)")
    edges = set()
    for path in sorted(lib.rglob("*")):
        if path.suffix not in (".h", ".cpp") or not path.is_file():
            continue
        own = path.relative_to(lib).parts[0]
        if own not in LAYER_OF:
            continue
        for n, text in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            m = INCLUDE.match(text)
            if not m or m.group(1) == own:
                continue
            dep = m.group(1)
            where = f"{path.relative_to(repo)}:{n}"
            if dep not in LAYER_OF:
                problems.append(f"{where}: includes \"{dep}/...\", which is not a libdda folder with a layer")
                continue
            edges.add((own, dep))
            if LAYER_OF[dep] > LAYER_OF[own]:
                problems.append(f"{where}: {own} (layer {LAYER_OF[own]}) includes {dep} (layer {LAYER_OF[dep]}): upward include")
            elif LAYER_OF[dep] == LAYER_OF[own]:
                problems.append(f"{where}: {own} includes {dep}, a folder of the same layer {LAYER_OF[own]}: move the shared part down")
    # Cycles cannot exist when every edge points strictly down; checked anyway so that a future
    # edit of LAYERS that allows sideways edges still cannot hide one.
    graph = {}
    for a, b in edges:
        graph.setdefault(a, set()).add(b)
    state = {}

    def visit(node, stack):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                problems.append("folder cycle: " + " -> ".join(stack[stack.index(nxt):] + [nxt]) if nxt in stack else f"folder cycle through {nxt}")
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return problems


def main() -> int:
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    problems = check(repo)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} problem(s)", file=sys.stderr)
        return 1
    print(f"check_layers: libdda's {len(LAYER_OF)} folders include only downwards")
    return 0


if __name__ == "__main__":
    sys.exit(main())
