#!/usr/bin/env python3
"""The layout contract checked against the tree: rooms, paths, anchors and room lists.

1. Rooms. Each top folder's README.md (voxel/, bridge/, sim/, tools/) has a table
   `| room | holds | uses rooms | may use |`. For every .h/.cc file in a room:
     - each `#include "top/room/..."` names its own room or one listed under "uses rooms";
     - each third-party `#include <...>` belongs to a library listed under "may use".
2. Paths. Every repository path named in a comment (C++, Python, shell, CMake, TOML, YAML) or a
   Markdown file exists: a token that starts with a top folder of the repository (`sim/search/`,
   `docs/method.md`, `tests/README.md`, brace lists and globs expanded), or a path into a subfolder of
   the file's own folder (`imaging/volume_io_itk.cc` in voxel/README.md). EXAMPLE_PATHS lists the
   few that name no file on purpose. The shared design and style notes are not in the repository: a
   section of them ("DESIGN §n") is refused in favour of a `docs/method.md#<anchor>` link, and a
   comment that names an issue ("issue" and a number or a quoted title) is refused too.
3. Anchors. Every `docs/method.md#<anchor>` cited in prose is a heading of docs/method.md (the same
   anchors as tests/docs/check_links.py: MkDocs's and GitHub's slugs agree on it).
4. Room lists. The rooms of a top folder are its subfolders, and `.` when the folder itself holds
   code. Its README's table lists exactly those; a count in its text ("Six rooms") says how many;
   and any Markdown table row `| `sim/` | `scene`, `search`, ... |` lists exactly those.
Exit 0 when the tree keeps the contract; otherwise one line per violation (file:line: ...) and exit 1.
Usage: check_layout.py SOURCE_DIR | --self-test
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


# --- rules 2-4: paths, anchors and room lists in comments and Markdown --------------------------

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs"))
import check_links  # noqa: E402  (the Markdown anchors, shared with the link check)

# Paths that name no file on purpose: examples in docs and comments.
EXAMPLE_PATHS = {
    "scenes/x.toml",                          # the file of an example error message
    "scenes/ankle.toml",                      # the file of an example error message
    "tests/tools/studio_e2e/node_modules",    # made by `npm ci` (tools/install_deps.sh)
}
SKIP_DIRS = {".git", "site", "node_modules", "runs", "out", "studies", "__pycache__"}
C_LIKE = (".h", ".cc", ".mjs", ".js")
HASH_COMMENTED = (".py", ".sh", ".cmake", ".toml", ".yaml", ".yml")
HASH_COMMENTED_NAMES = {"CMakeLists.txt", "Snakefile", "run"}
FOLDER_PATH = re.compile(r"(?<![\w./$<-])(\.?[A-Za-z_][\w-]*/[\w./{},*+-]*)")
METHOD_ANCHOR = re.compile(r"docs/method\.md#([\w-]+)")
DESIGN_CITATION = re.compile(r"(?:DESIGN|STYLE)(?:\.md)?\s*§")
# The word "issue" followed by a number or a quoted title names the tracker's ticket, which tells a
# reader nothing about the code a year later.
ISSUE_REFERENCE = re.compile(r"\bissues? (?:\d+|\"[^\"]+\")", re.IGNORECASE)
# The changelog may say which change came from where.
ISSUES_ALLOWED = {"CHANGELOG.md"}


# Data, not prose: fuzz seeds are inputs whose bytes matter.
SKIP_PROSE = {os.path.join("tests", "fuzz", "corpus")}


def walk_files(source):
    for dirpath, dirnames, files in os.walk(source):
        if os.path.relpath(dirpath, source) in SKIP_PROSE:
            dirnames[:] = []
            continue
        dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build"))
        for name in sorted(files):
            yield os.path.join(dirpath, name)


def c_comments(text):
    """(line, text) of every // and /* */ comment, string and character literals skipped."""
    out = []
    i, n, line = 0, len(text), 1
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append((line, text[i:j]))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i)
            j = n if j < 0 else j + 2
            for k, piece in enumerate(text[i:j].split("\n")):
                out.append((line + k, piece))
            line += text.count("\n", i, j)
            i = j
        elif text[i] == '"' and i > 0 and text[i - 1] == "R" and re.match(r'"([^(\s]*)\(', text[i:]):
            delimiter = ")" + re.match(r'"([^(\s]*)\(', text[i:]).group(1) + '"'
            j = text.find(delimiter, i)
            j = n if j < 0 else j + len(delimiter)
            line += text.count("\n", i, j)
            i = j
        elif text[i] in "\"'":
            quote, j = text[i], i + 1
            while j < n and text[j] != quote and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            i = j + 1
        else:
            if text[i] == "\n":
                line += 1
            i += 1
    return out


def hash_comments(text):
    out = []
    for number, line in enumerate(text.split("\n"), 1):
        m = re.search(r"(?:^|\s)#(.*)$", line)
        if m:
            out.append((number, m.group(1)))
    return out


def prose(path):
    """(line, text) of the parts of a file that are prose: comments, or all of a Markdown file."""
    name = os.path.basename(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (UnicodeDecodeError, OSError):
        return []
    if name.endswith(".md"):
        return list(enumerate(text.split("\n"), 1))
    if name.endswith(C_LIKE):
        return c_comments(text)
    if name.endswith(HASH_COMMENTED) or name in HASH_COMMENTED_NAMES:
        return hash_comments(text)
    return []


def expand(token):
    """Brace lists expanded: scenes/real/jma_norm0{1,3}.toml -> the two files."""
    parts = re.split(r"\{([^{}]*)\}", token)
    names = [""]
    for k, part in enumerate(parts):
        names = [a + b for a in names for b in (part.split(",") if k % 2 else [part])]
    return names


def path_exists(base, name):
    full = os.path.join(base, name)
    if "*" in name:
        import glob
        return bool(glob.glob(full))
    return os.path.exists(full)


def top_folders(source):
    return {d for d in os.listdir(source) if os.path.isdir(os.path.join(source, d)) and d not in SKIP_DIRS
            and not d.startswith("build") and (not d.startswith(".") or d == ".ci")}


def run_paths(source):
    """Rule 2: every repository path named in prose exists; no citation of the design notes."""
    tops = top_folders(source)
    problems, checked = [], 0
    for path in walk_files(source):
        rel = os.path.relpath(path, source).replace(os.sep, "/")
        here = os.path.dirname(path)
        for number, text in prose(path):
            if ISSUE_REFERENCE.search(text) and rel not in ISSUES_ALLOWED:
                problems.append(f"{rel}:{number}: names an issue ({ISSUE_REFERENCE.search(text).group(0)}): say what "
                                f"the code does instead")
            if DESIGN_CITATION.search(text):
                problems.append(f"{rel}:{number}: cites the shared design or style notes ("
                                f"{DESIGN_CITATION.search(text).group(0)}), which are not in the repository: cite "
                                f"the page of docs/ that says it (docs/method.md#<anchor>) instead")
            for m in FOLDER_PATH.finditer(text):
                if text[m.end():m.end() + 1] in ("$", "<"):
                    continue  # a pattern (scenes/real/jma_norm$n.toml, tests/<folder>/...), not a path
                token = m.group(1).split("#")[0].rstrip(".,:;)'\"`")
                first = token.split("/")[0]
                if first in tops:
                    base = source
                elif (first and first not in SKIP_DIRS and os.path.isdir(os.path.join(here, first))
                      and "." in token.split("/")[-1]):
                    # A path relative to the file's own folder; never one into an output folder (runs/,
                    # out/: the README's main job makes runs/track, and runs/subject is an example).
                    base = here
                else:
                    continue
                if token in EXAMPLE_PATHS:
                    continue
                for name in expand(token):
                    checked += 1
                    if not path_exists(base, name):
                        where = "" if base == source else f" (relative to {os.path.relpath(here, source)}/)"
                        problems.append(f"{rel}:{number}: names {name}{where}, which does not exist")
    return problems, checked


def run_anchors(source):
    """Rule 3: every docs/method.md#<anchor> cited in prose (comments, Markdown) is an anchor of it."""
    method = os.path.join(source, "docs", "method.md")
    known = check_links.anchors(method) if os.path.exists(method) else set()
    problems, checked = [], 0
    for path in walk_files(source):
        rel = os.path.relpath(path, source).replace(os.sep, "/")
        for number, line in prose(path):
            for m in METHOD_ANCHOR.finditer(line):
                checked += 1
                if m.group(1) not in known:
                    problems.append(f"{rel}:{number}: docs/method.md#{m.group(1)}: no such heading in docs/method.md")
    return problems, checked


COUNT_WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
               "nine": 9, "ten": 10}
COUNT = re.compile(r"\b(" + "|".join(COUNT_WORDS) + r") rooms?\b", re.IGNORECASE)
ROOM_LIST_ROW = re.compile(r"^\|\s*\[?`([\w.]+)/`\]?(?:\([^)]*\))?\s*\|\s*((?:`[^`]+`\s*,?\s*)+)\|")


def rooms_on_disk(source, top):
    """A top folder's rooms: its subfolders, and `.` when the folder itself holds code."""
    folder = os.path.join(source, top)
    rooms = {d for d in os.listdir(folder) if os.path.isdir(os.path.join(folder, d)) and not d.startswith(".")
             and d not in SKIP_DIRS}
    if any(name.endswith((".h", ".cc")) for name in os.listdir(folder)):
        rooms.add(".")
    return rooms


def run_rooms(source):
    """Rule 4: each README's room table and count, and every room list in a table, match the disk."""
    problems = []
    disk = {top: rooms_on_disk(source, top) for top in TOPS}
    for top in TOPS:
        readme = f"{top}/README.md"
        listed = set(read_table(source, top))
        if listed != disk[top]:
            problems.append(f"{readme}: the room table lists {sorted(listed)}, the folder holds {sorted(disk[top])}")
        with open(os.path.join(source, readme), encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                for m in COUNT.finditer(line):
                    if COUNT_WORDS[m.group(1).lower()] != len(disk[top]):
                        problems.append(f"{readme}:{number}: says \"{m.group(0)}\", the folder holds "
                                        f"{len(disk[top])} ({', '.join(sorted(disk[top]))})")
    for path in walk_files(source):
        if not path.endswith(".md"):
            continue
        rel = os.path.relpath(path, source).replace(os.sep, "/")
        for number, line in check_links.prose_lines(open(path, encoding="utf-8").read()):
            m = ROOM_LIST_ROW.match(line)
            if not m or m.group(1) not in disk:
                continue
            listed = set(re.findall(r"`([^`]+)`", m.group(2)))
            if listed != disk[m.group(1)]:
                problems.append(f"{rel}:{number}: lists the rooms of {m.group(1)}/ as {sorted(listed)}, the "
                                f"folder holds {sorted(disk[m.group(1)])}")
    return problems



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
    print("check_layout self-test: the two planted include violations were found, nothing else")
    return self_test_prose()


def self_test_prose():
    """Rules 2-4 must fail a tree with a stale path, a design-notes citation, an issue named in a
    comment, a missing anchor, a room
    table and count that miss a room, and a room list that names a room not on disk; and pass its
    existing path, its example path, a path in a string literal and the fuzz seeds."""
    import tempfile
    files = {
        "voxel/README.md": "Two rooms.\n\n| room | holds | uses rooms | may use |\n|---|---|---|---|\n"
                           "| `base` | x | — | Eigen |\n| `contact` | x | base | Eigen |\n",
        "voxel/base/grid.h": "// see voxel/base/grid.h, sim/scene/missing.h and scenes/x.toml\n"
                             "// the kernel of DESIGN §3\n"
                             "// docs/method.md#volume-constraint and docs/method.md#no-such-heading\n"
                             "const char* s = \"sim/in_a_string.h\";  // a string is not prose\n",
        "voxel/contact/overlap.h": "// voxel/contact/overlap.h: fine\n// the campaign of issue 13\n",
        "voxel/imaging/volume.h": "\n",
        "bridge/README.md": "| `render` | x | voxel/base | OSMesa |\n",
        "bridge/render/renderer.h": "\n",
        "sim/README.md": "One room.\n\n| `scene` | x | voxel/base | toml++ |\n",
        "sim/scene/pose.h": "\n",
        "tools/README.md": "| `.` | x | sim/scene | CLI11 |\n",
        "tools/main.cc": "\n",
        "docs/method.md": "# Method\n\n## Volume constraint\n",
        "docs/development.md": "| `sim/` | `scene`, `search` | x |\n| `voxel/` | `base`, `contact`, `imaging` | x |\n",
        "tests/fuzz/corpus/scene/seed.toml": "# DESIGN §6, sim/no_such_file.h\n",
    }
    with tempfile.TemporaryDirectory() as tmp:
        for rel, text in files.items():
            os.makedirs(os.path.dirname(os.path.join(tmp, rel)), exist_ok=True)
            with open(os.path.join(tmp, rel), "w", encoding="utf-8") as f:
                f.write(text)
        found = run_paths(tmp)[0] + run_anchors(tmp)[0] + run_rooms(tmp)
        got = sorted(p.split(": ")[0] for p in found)
        expected = sorted(["voxel/base/grid.h:1", "voxel/base/grid.h:2", "voxel/base/grid.h:3", "voxel/README.md",
                           "voxel/README.md:1", "docs/development.md:1", "voxel/contact/overlap.h:2"])
        if got != expected:
            print(f"check_layout self-test: expected path, anchor and room violations at {expected}, got {got}:")
            for p in found:
                print("  " + p)
            return 1
    print("check_layout self-test: the seven planted path, issue, anchor and room-list violations were found, nothing else")
    return 0


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--self-test":
        return self_test()
    source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    problems, checked = run(source)
    path_problems, paths = run_paths(source)
    anchor_problems, anchors = run_anchors(source)
    room_problems = run_rooms(source)
    everything = problems + path_problems + anchor_problems + room_problems
    for p in everything:
        print(p)
    print(f"check_layout: {checked} files' includes, {paths} paths, {anchors} method anchors, room lists of "
          f"{', '.join(TOPS)}: {len(everything)} violations")
    return 1 if everything else 0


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
