#!/usr/bin/env python3
"""The layout contract (voxel/, bridge/, sim/, tools/ README tables) checked against the code.

Each top folder's README.md has a table `| room | holds | uses rooms | may use |`. For every .h/.cc
file in a room this checks that
  - each `#include "top/room/..."` names its own room or one listed under "uses rooms";
  - each third-party `#include <...>` belongs to a library listed under "may use".
Exit 0 when the code keeps the contract; otherwise one line per violation (file:line: ...) and exit 1.
Usage: check_layout.py SOURCE_DIR
"""
import os
import re
import sys

TOPS = ["voxel", "bridge", "sim", "tools"]

# Third-party headers -> the library name the READMEs use. The C and C++ standard libraries and POSIX
# are always allowed and are recognised as "anything not matched here".
LIBRARIES = [
    (r"^Eigen/", "Eigen"),
    (r"^toml\+\+/", "toml++"),
    (r"^nlohmann/", "nlohmann-json"),
    (r"^(itk|gdcm|vnl|vcl)", "ITK"),
    (r"^zlib\.h$", "zlib"),
    (r"^png\.h$", "libpng"),
    (r"^fcl/", "FCL"),
    (r"^ccd/", "libccd"),
    (r"^(btBulletCollisionCommon\.h|btBulletDynamicsCommon\.h|BulletCollision/|BulletDynamics/|LinearMath/)", "Bullet"),
    (r"^GL/", "OSMesa"),
    (r"^(libavcodec|libavformat|libavutil|libswscale)/", "libav"),
    (r"^gif_lib\.h$", "giflib"),
    (r"^plplot\.h$", "PLplot"),
    (r"^CLI/", "CLI11"),
    (r"^httplib\.h$", "cpp-httplib"),
    (r"^(ft2build\.h|freetype/)", "FreeType"),
    (r"^pybind11/", "pybind11"),
    (r"^Python\.h$", "Python"),
]

ROW = re.compile(r"^\|\s*`([^`]+)`\s*\|[^|]*\|([^|]*)\|([^|]*)\|\s*$")


def split_list(cell):
    cell = cell.strip()
    if cell in ("", "—", "-"):
        return set()
    return {x.strip() for x in cell.split(",") if x.strip()}


def read_table(source, top):
    rooms = {}
    path = os.path.join(source, top, "README.md")
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = ROW.match(line.rstrip("\n"))
            if m:
                rooms[m.group(1)] = (split_list(m.group(2)), split_list(m.group(3)))
    if not rooms:
        raise SystemExit(f"{path}: no room table (| room | holds | uses rooms | may use |)")
    return rooms


def room_of(rel, rooms):
    """The room a file belongs to: the longest listed room folder that contains it ('.' = the top)."""
    parts = rel.split("/")
    if len(parts) > 2 and parts[1] in rooms:
        return parts[1]
    return "." if "." in rooms else None


def self_test():
    """The checker must fail a tree that breaks its README: a base file using toml++ and a higher room."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        tables = {
            "voxel": "| room | holds | uses rooms | may use |\n|---|---|---|---|\n| `base` | x | — | Eigen |\n"
                     "| `contact` | x | base | Eigen |\n",
            "bridge": "| `render` | x | voxel/base | OSMesa |\n",
            "sim": "| `scene` | x | voxel/base | toml++ |\n",
            "tools": "| `.` | x | sim/scene | CLI11 |\n",
        }
        for top, table in tables.items():
            os.makedirs(os.path.join(tmp, top), exist_ok=True)
            with open(os.path.join(tmp, top, "README.md"), "w") as f:
                f.write(table)
        os.makedirs(os.path.join(tmp, "voxel", "base"))
        os.makedirs(os.path.join(tmp, "voxel", "contact"))
        with open(os.path.join(tmp, "voxel", "base", "grid.h"), "w") as f:
            f.write('#include <Eigen/Core>\n#include <toml++/toml.h>\n#include "voxel/contact/overlap.h"\n')
        with open(os.path.join(tmp, "voxel", "contact", "overlap.h"), "w") as f:
            f.write('#include "voxel/base/grid.h"\n#include <vector>\n')
        found, _ = run(tmp)
        expected = {"voxel/base/grid.h:2", "voxel/base/grid.h:3"}
        got = {p.split(": ")[0] for p in found}
        if got != expected:
            print(f"check_layout self-test: expected violations at {sorted(expected)}, got {sorted(got)}")
            return 1
    print("check_layout self-test: the two planted violations were found, nothing else")
    return 0


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--self-test":
        return self_test()
    source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    problems, checked = run(source)
    for p in problems:
        print(p)
    print(f"check_layout: {checked} files, {len(problems)} violations")
    return 1 if problems else 0


def run(source):
    tables = {top: read_table(source, top) for top in TOPS}
    problems = []
    checked = 0
    for top in TOPS:
        rooms = tables[top]
        for dirpath, _, files in os.walk(os.path.join(source, top)):
            for name in sorted(files):
                if not name.endswith((".h", ".cc")):
                    continue
                full = os.path.join(dirpath, name)
                rel = os.path.relpath(full, source).replace(os.sep, "/")
                room = room_of(rel, rooms)
                if room is None:
                    problems.append(f"{rel}: in no room of {top}/README.md")
                    continue
                uses, may_use = rooms[room]
                uses = {u if "/" in u else f"{top}/{u}" for u in uses}  # "base" in voxel/ = voxel/base
                own = top if room == "." else f"{top}/{room}"
                checked += 1
                with open(full, encoding="utf-8") as f:
                    for number, line in enumerate(f, 1):
                        m = re.match(r'\s*#\s*include\s*"([^"]+)"', line)
                        if m:
                            target = m.group(1)
                            parts = target.split("/")
                            if parts[0] not in TOPS:
                                continue
                            target_room = f"{parts[0]}/{parts[1]}" if len(parts) > 2 else parts[0]
                            if parts[0] == "tools" and len(parts) == 2:
                                target_room = "tools"
                            if target_room != own and target_room not in uses:
                                problems.append(f"{rel}:{number}: includes {target}, but {own} may use only "
                                                f"{', '.join(sorted(uses)) or 'no other room'} ({top}/README.md)")
                            continue
                        m = re.match(r"\s*#\s*include\s*<([^>]+)>", line)
                        if m:
                            header = m.group(1)
                            for pattern, library in LIBRARIES:
                                if re.search(pattern, header):
                                    if library not in may_use:
                                        problems.append(f"{rel}:{number}: includes <{header}> ({library}), which "
                                                        f"{own} may not use ({top}/README.md)")
                                    break
    return problems, checked


if __name__ == "__main__":
    sys.exit(main())
