#!/usr/bin/env python3
"""The layers of docs/architecture.md, checked on every #include of the sources.

usage: layers_test.py REPO

Each folder may include the project's headers only from the folders listed for it, and none of
the libraries it must not know (the engine no VTK or Qt; render, the filters and the viewer no
engine). A
rule broken prints the file, the line and the rule, and the exit code is 1. The test fails too when
a folder it checks has no source file (a moved tree must move the rules with it).
"""
import os
import re
import sys

# folder: (project folders it may include from, library header patterns it must not include).
# The longest matching folder applies.
NO_VTK_QT = [r"^vtk", r"^Q[A-Z]", r"^Qt", r"^QVTK"]
NO_MPI = [r"^mpi"]
RULES = {
    # The pore library: of the engine's core only its two headers that include nothing of it.
    "engine/pore": (["engine/pore/", "engine/core/vec3.hpp", "engine/core/team_region.hpp"], NO_VTK_QT + NO_MPI + [r"^hdf5", r"^nlohmann/"]),
    # The engine's folders, each on those before it: core, scene, io, protocol.
    "engine/core": (["engine/core/", "engine/pore/"], NO_VTK_QT + NO_MPI + [r"^hdf5", r"^nlohmann/", r"^toml"]),
    "engine/scene": (["engine/core/", "engine/pore/", "engine/scene/"], NO_VTK_QT + NO_MPI + [r"^hdf5"]),
    "engine/io": (["engine/core/", "engine/pore/", "engine/scene/", "engine/io/"], NO_VTK_QT + NO_MPI),
    "engine/protocol": (["engine/core/", "engine/pore/", "engine/parallel/", "engine/scene/", "engine/io/", "engine/protocol/"], NO_VTK_QT + NO_MPI),
    # A distributed run: the decomposition on the engine's Comm interface (no MPI), and that
    # interface on MPI, which nothing else in the engine includes, with the MPI-IO of the files the
    # ranks write together (io's hdf5::Collective).
    "engine/parallel": (["engine/core/", "engine/parallel/"], NO_VTK_QT + NO_MPI + [r"^hdf5", r"^nlohmann/", r"^toml"]),
    "engine/mpi": (["engine/core/comm.hpp", "engine/io/hdf5_file.hpp", "engine/mpi/"], NO_VTK_QT + [r"^nlohmann/", r"^toml"]),
    "export": (["engine/", "export/"], [r"^Q[A-Z]", r"^Qt"]),
    "render": (["render/"], [r"^Q[A-Z]", r"^Qt", r"^CGAL/", r"^hdf5"]),
    "vtkfilters": ([], [r"^Q[A-Z]", r"^Qt", r"^CGAL/", r"^hdf5"]),
    # The viewer reads run directories through render/ and measures with the filters' module.
    "gui": (["gui/", "render/"], [r"^CGAL/", r"^hdf5", r"^toml"]),
    # Catalyst hands the export's datasets of a state to ParaView.
    "catalyst": (["engine/", "export/", "catalyst/"], [r"^Q[A-Z]", r"^Qt", r"^CGAL/", r"^hdf5"]),
    # The Python module wires the engine and the snapshot export, as apps/ does.
    "python": (["engine/", "export/", "python/"], [r"^Q[A-Z]", r"^Qt", r"^CGAL/"]),
}
PROJECT_ROOTS = ("engine/", "export/", "render/", "vtkfilters/", "apps/", "gui/", "python/", "catalyst/", "tests/", "bench/")
SOURCE = re.compile(r"\.(c|cc|cpp|cxx|h|hh|hpp|hxx)$")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def rule_for(path):
    best = None
    for folder in RULES:
        if path.startswith(folder + "/") and (best is None or len(folder) > len(best)):
            best = folder
    return best


def check(repo):
    broken, seen = [], {folder: 0 for folder in RULES}
    for top in ("engine", "export", "render", "vtkfilters", "gui", "python", "catalyst"):
        for dirpath, _, files in os.walk(os.path.join(repo, top)):
            for name in sorted(files):
                if not SOURCE.search(name):
                    continue
                path = os.path.relpath(os.path.join(dirpath, name), repo)
                folder = rule_for(path)
                if folder is None:
                    broken.append(f"{path}: in no layer of {__file__}: place it in one")
                    continue
                seen[folder] += 1
                allowed, forbidden = RULES[folder]
                with open(os.path.join(repo, path), errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        header = m.group(2)
                        if header.startswith(PROJECT_ROOTS):
                            if not any(header == a or (a.endswith("/") and header.startswith(a))
                                       for a in allowed):
                                broken.append(f"{path}:{number}: includes {header}: {folder}/ may "
                                              f"include only {', '.join(allowed) or 'its own headers'}")
                        elif any(re.search(p, header) for p in forbidden):
                            broken.append(f"{path}:{number}: includes {header}: {folder}/ must not "
                                          "know that library")
    for folder, count in seen.items():
        if count == 0:
            broken.append(f"{folder}/: no source file found: update the rules in {__file__}")
    return broken


def main(repo):
    broken = check(repo)
    for b in broken:
        print(b)
    if broken:
        print(f"layers_test: {len(broken)} includes break the layers")
        return 1
    print("layers_test: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
