"""The cohort workflow's manifest and config, checked up front (the Snakefile imports this file).

    python3 manifest.py MANIFEST.csv [--config CONFIG.yaml]   # check by hand: the rows, or the first error

Every problem is one ManifestError whose text is `FILE:LINE: column: message` (LINE 1 is the
header), raised before any job runs, so that a missing bone or a bad subject name is not found inside
a failed job in Snakemake's output. The rules:

- columns: the header names each column once, from COLUMNS; `subject` and `side` are required;
- subject: 1 to 64 letters, digits, `-`, `_` or `.`, not starting with `.` (so never `.` or `..`:
  a subject is a folder name under subjects/), each subject once;
- side: `right` or `left`;
- fixed, moving: both given, or a ready `scene`; a bone is a mesh file (.stl .obj .ply .vtk .vtp) or
  a label map `FILE.nii.gz:LABEL[,LABEL]` (labels whole numbers 1 to 65535);
- fixed_kinematics, moving_kinematics: both or neither;
- every path (after `${VAR}` expansion; an unset variable is an error naming it) is resolved against
  the manifest's folder and must be an existing regular file;
- the file: a regular file of at most 16 MiB, UTF-8 (a byte order mark is allowed), at least one
  subject, no NUL bytes, every row as wide as the header.

The config values the rules use are checked the same way (`config: key: message`): rom_grid (two
`DOF=FROM:TO:BY`, finite numbers), rom_threshold (a finite number in (0, 1]), threads (1 to 256).
"""
import csv
import io
import math
import os
import re
import sys

COLUMNS = ["subject", "fixed", "moving", "side", "fixed_kinematics", "moving_kinematics", "scene"]
PATH_COLUMNS = ["fixed", "moving", "fixed_kinematics", "moving_kinematics", "scene"]
MESH_EXTENSIONS = (".stl", ".obj", ".ply", ".vtk", ".vtp")
MAX_BYTES = 16 << 20
SUBJECT = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}$")
VARIABLE = re.compile(r"\$\{([^}]*)\}|\$([A-Za-z_][A-Za-z0-9_]*)")
DOFS = {"horizontal", "depth", "roll", "pitch", "yaw", "x", "z", "ry", "rx", "rz"}


class ManifestError(ValueError):
    """One problem of the manifest or the config, as `FILE:LINE: column: message`."""


def _fail(path, line, column, message):
    # One line whatever the file holds: control characters in quoted values are shown escaped.
    message = "".join(c if c.isprintable() else repr(c)[1:-1] for c in message)
    if line <= 0:  # the file as a whole
        raise ManifestError("%s: %s: %s" % (path, column, message))
    raise ManifestError("%s:%d: %s: %s" % (path, line, column, message))


def _expand(text, path, line, column, environ):
    def one(match):
        name = match.group(1) if match.group(1) is not None else match.group(2)
        if not name or name not in environ:
            _fail(path, line, column, "${%s} is not set (set it, or give --config data=DIR for JOINTSYNTH_DATA)" % name)
        return environ[name]
    return VARIABLE.sub(one, text)


def _regular_file(file, path, line, column, what):
    if not os.path.lexists(file):
        _fail(path, line, column, "%s %s does not exist" % (what, file))
    if not os.path.exists(file):
        _fail(path, line, column, "%s %s is a dangling symbolic link" % (what, file))
    if not os.path.isfile(file):
        _fail(path, line, column, "%s %s is not a regular file" % (what, file))


def _bone(text, path, line, column, base, environ):
    """A bone's text, its file resolved against `base`, its labels checked."""
    text = _expand(text, path, line, column, environ)
    file, labels = text, None
    head, colon, tail = text.rpartition(":")
    if colon and re.fullmatch(r"[^/]*", tail) and not tail.lower().endswith(MESH_EXTENSIONS):
        file, labels = head, tail
        for label in labels.split(","):
            if not label.isdigit() or not 1 <= int(label) <= 65535:
                _fail(path, line, column, "label %r of %s: expected whole numbers 1 to 65535" % (label, file))
    elif not text.lower().endswith(MESH_EXTENSIONS):
        _fail(path, line, column, "%r: expected a mesh (%s) or FILE.nii.gz:LABEL" % (text, " ".join(MESH_EXTENSIONS)))
    file = os.path.normpath(os.path.join(base, file))
    _regular_file(file, path, line, column, "the bone")
    return file + (":" + labels if labels is not None else "")


def read_manifest(path, environ=None):
    """The rows by subject (paths resolved), or ManifestError (module comment)."""
    environ = os.environ if environ is None else environ
    try:
        if not os.path.isfile(path):
            _fail(path, 0, "file", "no such file" if not os.path.lexists(path) else "not a regular file")
        if os.path.getsize(path) > MAX_BYTES:
            _fail(path, 0, "file", "more than %d bytes; expected a manifest of subjects" % MAX_BYTES)
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        _fail(path, 0, "file", "cannot read it: %s" % e.strerror)
    return parse_manifest(raw, path, environ)


def parse_manifest(raw, path, environ=None):
    """read_manifest on the bytes `raw` (named `path`; its folder resolves the rows' paths)."""
    environ = os.environ if environ is None else environ
    if b"\0" in raw:
        _fail(path, raw[:raw.index(b"\0")].count(b"\n") + 1, "file", "holds a NUL byte; expected CSV text")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        _fail(path, raw[:e.start].count(b"\n") + 1, "file", "not UTF-8 text (byte %d)" % e.start)
    base = os.path.dirname(os.path.abspath(path))
    # Records with the file line each starts on (a quoted value may span lines).
    lines, starts = [], []
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    try:
        previous = 0
        for record in reader:
            lines.append(record)
            starts.append(previous + 1)
            previous = reader.line_num
    except csv.Error as e:
        _fail(path, reader.line_num, "file", "not CSV: %s" % e)
    if not lines or not any(c.strip() for c in lines[0]):
        _fail(path, 1, "columns", "no header; expected the columns %s" % ",".join(COLUMNS))
    header = [c.strip() for c in lines[0]]
    for c in header:
        if c not in COLUMNS:
            _fail(path, 1, "columns", "unknown column %r; expected columns from %s" % (c[:40], ",".join(COLUMNS)))
        if header.count(c) > 1:
            _fail(path, 1, "columns", "%s appears twice" % c)
    for c in ("subject", "side"):
        if c not in header:
            _fail(path, 1, "columns", "no %s column (columns: %s)" % (c, ",".join(COLUMNS)))
    rows, first_line = {}, {}
    for number, fields in zip(starts[1:], lines[1:]):
        if not any(f.strip() for f in fields):
            continue  # a blank line
        if len(fields) != len(header):
            _fail(path, number, "columns", "%d fields, but the header has %d" % (len(fields), len(header)))
        row = {k: "" for k in COLUMNS}
        row.update({k: v.strip() for k, v in zip(header, fields)})
        s = row["subject"]
        if not SUBJECT.match(s):
            _fail(path, number, "subject", "expected 1 to 64 letters, digits, - _ . not starting with '.', got %r" % s[:80])
        if s in rows:
            _fail(path, number, "subject", "%s appears twice (first on line %d)" % (s, first_line[s]))
        if row["side"] not in ("right", "left"):
            _fail(path, number, "side", "expected right or left, got %r" % row["side"][:40])
        if row["scene"]:
            scene = os.path.normpath(os.path.join(base, _expand(row["scene"], path, number, "scene", environ)))
            _regular_file(scene, path, number, "scene", "the scene")
            row["scene"] = scene
        elif not (row["fixed"] and row["moving"]):
            _fail(path, number, "fixed" if not row["fixed"] else "moving",
                  "give both bone files (fixed, moving), or a ready scene")
        for column in ("fixed", "moving"):
            if row[column]:
                row[column] = _bone(row[column], path, number, column, base, environ)
        if bool(row["fixed_kinematics"]) != bool(row["moving_kinematics"]):
            _fail(path, number, "fixed_kinematics" if not row["fixed_kinematics"] else "moving_kinematics",
                  "give both kinematics files or neither")
        for column in ("fixed_kinematics", "moving_kinematics"):
            if row[column]:
                file = os.path.normpath(os.path.join(base, _expand(row[column], path, number, column, environ)))
                _regular_file(file, path, number, column, "the kinematics file")
                row[column] = file
        rows[s] = row
        first_line[s] = number
    if not rows:
        _fail(path, 1, "subject", "no subjects after the header")
    return rows


def _number(text):
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def check_config(config, source="config"):
    """The config values the rules use (module comment); returns them checked."""
    def fail(key, message):
        raise ManifestError("%s: %s: %s" % (source, key, message))
    grid = config.get("rom_grid")
    if not isinstance(grid, (list, tuple)) or len(grid) != 2:
        fail("rom_grid", "expected two DOF=FROM:TO:BY entries, got %r" % (grid,))
    for entry in grid:
        m = re.match(r"^([a-z]+)=([^:]+):([^:]+):([^:]+)$", str(entry))
        if not m or m.group(1) not in DOFS:
            fail("rom_grid", "expected DOF=FROM:TO:BY with DOF one of %s, got %r" % (", ".join(sorted(DOFS)), entry))
        values = [_number(v) for v in m.groups()[1:]]
        if any(v is None for v in values):
            fail("rom_grid", "expected finite numbers FROM:TO:BY, got %r" % entry)
        if values[2] == 0:
            fail("rom_grid", "BY is 0 in %r" % entry)
    threshold = config.get("rom_threshold", 0.5)
    value = _number(threshold) if not isinstance(threshold, bool) else None
    if value is None or not 0 < value <= 1:
        fail("rom_threshold", "expected a finite number in (0, 1], got %r" % (threshold,))
    threads = config.get("threads", 2)
    if isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= 256:
        fail("threads", "expected a whole number 1 to 256, got %r" % (threads,))
    return {"rom_grid": list(grid), "rom_threshold": value, "threads": threads}


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    try:
        rows = read_manifest(argv[1])
        if "--config" in argv:
            import yaml  # noqa: PLC0415 - only for the check by hand
            with open(argv[argv.index("--config") + 1]) as f:
                check_config(yaml.safe_load(f) or {}, argv[argv.index("--config") + 1])
    except ManifestError as e:
        print(e, file=sys.stderr)
        return 1
    for s, row in rows.items():
        print("%s: %s" % (s, ", ".join("%s=%s" % (k, v) for k, v in row.items() if v and k != "subject")))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
