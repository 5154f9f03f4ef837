"""An independent reader of OpenSim 4 models, for the tests of sim/run/opensim_export.h.

Written from OpenSim 4's documented definitions, not from the exporter:
  - the structure checker encodes OpenSim 4's model elements (names, nesting, required properties)
    as OpenSim 4.x writes them in its .osim files (OpenSimDocument Version >= 40000);
  - SimmSpline is Forsythe, Malcolm and Moler's cubic spline ("Computer Methods for Mathematical
    Computations", the SPLINE routine that OpenSim's SimmSpline documents): interpolating, C2, with
    the third derivative at each end equal to that of the cubic through the four end knots (n >= 4),
    zero (n = 3: one parabola), a straight line for n = 2, and linear extrapolation with the end
    slopes outside the knots. It is solved here as a dense linear system in the knots' second
    derivatives, not by the exporter's or OpenSim's own recurrence;
  - a CustomJoint's SpatialTransform places the child frame C in the parent frame P as
    R_PC = R(v1, q1) R(v2, q2) R(v3, q3) (each rotation about its axis in the frame turned by the ones
    before), p_PC = q4 v4 + q5 v5 + q6 v6 (in P), and a PhysicalOffsetFrame's orientation is the
    body-fixed x-y-z sequence R_x(a) R_y(b) R_z(c);
  - a body's pose in ground follows the joint tree: X_G_child = X_G_parent X_parent_P X_PC(q) X_child_C^-1.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np


class ModelError(AssertionError):
    pass


# ----------------------------------------------------------------------------------------------------
# Structure: OpenSim 4's elements, what each must and may hold.

FUNCTION_PROPERTIES = {
    "Constant": {"value": 1},
    "LinearFunction": {"coefficients": 2},
    "SimmSpline": {"x": None, "y": None},
    "NaturalCubicSpline": {"x": None, "y": None},
    "PiecewiseLinearFunction": {"x": None, "y": None},
    "PolynomialFunction": {"coefficients": None},
}
JOINT_TYPES = {"CustomJoint", "WeldJoint", "PinJoint", "SliderJoint", "BallJoint", "FreeJoint", "UniversalJoint",
               "PlanarJoint", "GimbalJoint", "EllipsoidJoint"}
MODEL_CHILDREN_ALLOWED = {"defaults", "components", "Ground", "gravity", "credits", "publications", "length_units",
                          "force_units", "assembly_accuracy", "BodySet", "JointSet", "ConstraintSet", "ForceSet",
                          "MarkerSet", "ContactGeometrySet", "ControllerSet", "ComponentSet", "ProbeSet"}
COORDINATE_REQUIRED = {"default_value": 1, "default_speed_value": 1, "range": 2, "clamped": "bool", "locked": "bool",
                       "prescribed": "bool"}
COORDINATE_ALLOWED = set(COORDINATE_REQUIRED) | {"prescribed_function", "is_free_to_satisfy_constraints"}
TRANSFORM_AXES = ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"]


def numbers(element: ET.Element | None, count: int | None, where: str) -> list[float]:
    if element is None:
        raise ModelError(f"{where}: missing")
    text = (element.text or "").split()
    try:
        values = [float(t) for t in text]
    except ValueError:
        raise ModelError(f"{where}: not numbers: {element.text!r}") from None
    if count is not None and len(values) != count:
        raise ModelError(f"{where}: expected {count} numbers, got {len(values)}")
    if not all(math.isfinite(v) for v in values):
        raise ModelError(f"{where}: not finite")
    return values


def boolean(element: ET.Element | None, where: str) -> bool:
    if element is None or (element.text or "").strip() not in ("true", "false"):
        raise ModelError(f"{where}: expected true or false")
    return element.text.strip() == "true"


def only_children(element: ET.Element, allowed: set[str], where: str) -> None:
    for child in element:
        if child.tag not in allowed:
            raise ModelError(f"{where}: unexpected <{child.tag}>")


def one(element: ET.Element, tag: str, where: str) -> ET.Element:
    found = element.findall(tag)
    if len(found) != 1:
        raise ModelError(f"{where}: expected one <{tag}>, found {len(found)}")
    return found[0]


def named(element: ET.Element, where: str) -> str:
    name = element.get("name")
    if not name or any(c in name for c in " /\\\t\n"):
        raise ModelError(f"{where}: <{element.tag}> needs a name without spaces or slashes, got {name!r}")
    return name


def unique_names(elements: list[ET.Element], where: str) -> None:
    names = [e.get("name") for e in elements]
    if len(set(names)) != len(names):
        raise ModelError(f"{where}: names are not unique: {names}")


def check_function(element: ET.Element, where: str) -> None:
    if element.get("name") != "function":
        raise ModelError(f"{where}: a transform axis's function is written as <Type name=\"function\">")
    spec = FUNCTION_PROPERTIES.get(element.tag)
    if spec is None:
        raise ModelError(f"{where}: unknown function <{element.tag}>")
    only_children(element, set(spec), where)
    values = {prop: numbers(element.find(prop), count, f"{where}/{prop}") for prop, count in spec.items()}
    if "x" in values:
        x, y = values["x"], values["y"]
        if len(x) != len(y) or len(x) < 2:
            raise ModelError(f"{where}: x and y need the same length >= 2, got {len(x)} and {len(y)}")
        if any(b <= a for a, b in zip(x, x[1:])):
            raise ModelError(f"{where}: x must increase strictly")


def check_offset_frame(frame: ET.Element, where: str) -> None:
    named(frame, where)
    only_children(frame, {"FrameGeometry", "attached_geometry", "WrapObjectSet", "socket_parent", "translation",
                          "orientation"}, where)
    if not (one(frame, "socket_parent", where).text or "").strip():
        raise ModelError(f"{where}/socket_parent: empty")
    numbers(frame.find("translation"), 3, f"{where}/translation")
    numbers(frame.find("orientation"), 3, f"{where}/orientation")


def check_coordinate(c: ET.Element, where: str) -> None:
    named(c, where)
    only_children(c, COORDINATE_ALLOWED, where)
    for prop, kind in COORDINATE_REQUIRED.items():
        if kind == "bool":
            boolean(c.find(prop), f"{where}/{prop}")
        else:
            numbers(c.find(prop), kind, f"{where}/{prop}")
    lo, hi = numbers(c.find("range"), 2, f"{where}/range")
    if lo > hi:
        raise ModelError(f"{where}/range: min above max")


def check_joint(joint: ET.Element, where: str) -> None:
    named(joint, where)
    allowed = {"socket_parent_frame", "socket_child_frame", "coordinates", "reverse", "frames"}
    if joint.tag == "CustomJoint":
        allowed.add("SpatialTransform")
    only_children(joint, allowed, where)
    for socket in ("socket_parent_frame", "socket_child_frame"):
        if not (one(joint, socket, where).text or "").strip():
            raise ModelError(f"{where}/{socket}: empty")
    frames = joint.find("frames")
    if frames is not None:
        only_children(frames, {"PhysicalOffsetFrame"}, f"{where}/frames")
        unique_names(list(frames), f"{where}/frames")
        for f in frames:
            check_offset_frame(f, f"{where}/frames/{f.get('name')}")
    coordinates = joint.find("coordinates")
    names = set()
    if coordinates is not None:
        only_children(coordinates, {"Coordinate"}, f"{where}/coordinates")
        unique_names(list(coordinates), f"{where}/coordinates")
        for c in coordinates:
            check_coordinate(c, f"{where}/coordinates/{c.get('name')}")
            names.add(c.get("name"))
    if joint.tag == "WeldJoint" and names:
        raise ModelError(f"{where}: a WeldJoint has no coordinates")
    if joint.tag == "CustomJoint":
        st = one(joint, "SpatialTransform", where)
        axes = list(st)
        if [a.tag for a in axes] != ["TransformAxis"] * 6 or [a.get("name") for a in axes] != TRANSFORM_AXES:
            raise ModelError(f"{where}/SpatialTransform: expected TransformAxis {', '.join(TRANSFORM_AXES)} in order")
        vectors = []
        for a in axes:
            w = f"{where}/SpatialTransform/{a.get('name')}"
            only_children(a, {"coordinates", "axis"} | set(FUNCTION_PROPERTIES), w)
            used = (one(a, "coordinates", w).text or "").split()
            if not set(used) <= names:
                raise ModelError(f"{w}/coordinates: {used} are not all coordinates of the joint ({sorted(names)})")
            v = np.array(numbers(a.find("axis"), 3, f"{w}/axis"))
            if np.linalg.norm(v) == 0:
                raise ModelError(f"{w}/axis: zero")
            vectors.append(v / np.linalg.norm(v))
            functions = [c for c in a if c.tag in FUNCTION_PROPERTIES]
            if len(functions) != 1:
                raise ModelError(f"{w}: expected one function, found {len(functions)}")
            check_function(functions[0], w)
            if used and functions[0].tag == "Constant":
                raise ModelError(f"{w}: a Constant depends on no coordinate")
            if not used and functions[0].tag != "Constant":
                raise ModelError(f"{w}: a function of no coordinate must be a Constant")
        for group, name in ((vectors[:3], "rotation"), (vectors[3:], "translation")):
            if abs(np.linalg.det(np.array(group))) < 1e-6:
                raise ModelError(f"{where}/SpatialTransform: the {name} axes are not independent")


def check_structure(root: ET.Element) -> None:
    """Raises ModelError unless `root` is an OpenSim 4 document holding a consistent model tree."""
    if root.tag != "OpenSimDocument" or int(root.get("Version", "0")) < 40000:
        raise ModelError("the root must be <OpenSimDocument Version=\"40000\"> (OpenSim 4) or later")
    model = one(root, "Model", "OpenSimDocument")
    named(model, "Model")
    only_children(model, MODEL_CHILDREN_ALLOWED, "Model")
    ground = one(model, "Ground", "Model")
    if ground.get("name") != "ground":
        raise ModelError("Model/Ground: must be named ground")
    units = model.find("length_units")
    if units is not None and (units.text or "").strip() not in ("meters", "m"):
        raise ModelError("Model/length_units: the model must be in meters")
    numbers(model.find("gravity"), 3, "Model/gravity") if model.find("gravity") is not None else None
    body_set = one(model, "BodySet", "Model")
    joint_set = one(model, "JointSet", "Model")
    for set_element, name in ((body_set, "bodyset"), (joint_set, "jointset")):
        if set_element.get("name") != name:
            raise ModelError(f"Model/{set_element.tag}: must be named {name}")
        only_children(set_element, {"objects", "groups"}, f"Model/{set_element.tag}")
    bodies = list(one(body_set, "objects", "BodySet"))
    only_children(one(body_set, "objects", "BodySet"), {"Body"}, "BodySet/objects")
    unique_names(bodies, "BodySet/objects")
    for b in bodies:
        w = f"BodySet/{named(b, 'BodySet/objects')}"
        only_children(b, {"FrameGeometry", "attached_geometry", "WrapObjectSet", "mass", "mass_center", "inertia"}, w)
        if numbers(b.find("mass"), 1, f"{w}/mass")[0] <= 0:
            raise ModelError(f"{w}/mass: must be positive")
        numbers(b.find("mass_center"), 3, f"{w}/mass_center")
        I = numbers(b.find("inertia"), 6, f"{w}/inertia")
        tensor = np.array([[I[0], I[3], I[4]], [I[3], I[1], I[5]], [I[4], I[5], I[2]]])
        if np.linalg.eigvalsh(tensor).min() <= 0:
            raise ModelError(f"{w}/inertia: not positive definite")
        geometry = b.find("attached_geometry")
        if geometry is not None:
            for mesh in geometry:
                if mesh.tag != "Mesh":
                    continue
                mw = f"{w}/attached_geometry/{named(mesh, w)}"
                only_children(mesh, {"socket_frame", "input_transform", "scale_factors", "Appearance", "mesh_file"}, mw)
                one(mesh, "socket_frame", mw)
                numbers(mesh.find("scale_factors"), 3, f"{mw}/scale_factors")
                if not (one(mesh, "mesh_file", mw).text or "").strip():
                    raise ModelError(f"{mw}/mesh_file: empty")
    joints = list(one(joint_set, "objects", "JointSet"))
    for j in joints:
        if j.tag not in JOINT_TYPES:
            raise ModelError(f"JointSet/objects: unknown joint <{j.tag}>")
        check_joint(j, f"JointSet/{j.get('name')}")
    unique_names(joints, "JointSet/objects")
    # Every socket resolves, and the joints form a tree rooted at ground with one joint per body.
    body_names = {b.get("name") for b in bodies}
    children = []
    for j in joints:
        frames = {f.get("name"): f for f in (j.find("frames") or [])}
        ends = []
        for socket in ("socket_parent_frame", "socket_child_frame"):
            ends.append(resolve_frame(j.find(socket).text.strip(), frames, body_names, f"JointSet/{j.get('name')}"))
        parent, child = ends
        if child == "ground":
            raise ModelError(f"JointSet/{j.get('name')}: ground cannot be a child")
        children.append(child)
    if sorted(children) != sorted(body_names):
        raise ModelError(f"every body needs exactly one joint to its parent: bodies {sorted(body_names)}, "
                         f"children {sorted(children)}")


def resolve_frame(path: str, joint_frames: dict, body_names: set[str], where: str) -> str:
    """The body (or "ground") that a joint's frame socket ends on."""
    if path in joint_frames:
        path = joint_frames[path].find("socket_parent").text.strip()
    rest = path
    while rest.startswith("../"):
        rest = rest[3:]
    rest = rest.lstrip("/")
    if rest in ("ground",):
        return "ground"
    if rest.startswith("bodyset/") and rest[len("bodyset/"):] in body_names:
        return rest[len("bodyset/"):]
    if rest in body_names:
        return rest
    raise ModelError(f"{where}: the socket path {path!r} names no frame, body or ground")


# ----------------------------------------------------------------------------------------------------
# Functions.

def fmm_second_derivatives(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The knots' second derivatives M of Forsythe, Malcolm and Moler's interpolating cubic spline."""
    n = len(x)
    h = np.diff(x)
    A = np.zeros((n, n))
    b = np.zeros(n)
    # Interior: continuity of the first derivative.
    for i in range(1, n - 1):
        A[i, i - 1] = h[i - 1] / 6
        A[i, i] = (h[i - 1] + h[i]) / 3
        A[i, i + 1] = h[i] / 6
        b[i] = (y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]
    # Ends: the spline's third derivative on the end interval, (M1 - M0)/h0, equals 6 times the third
    # divided difference of the four end knots (the cubic through them); 0 when n = 3.
    def third_divided_difference(xs, ys):
        d = list(ys)
        for order in range(1, 4):
            d = [(d[i + 1] - d[i]) / (xs[i + order] - xs[i]) for i in range(len(d) - 1)]
        return d[0]
    if n >= 4:
        s0 = 6 * third_divided_difference(x[:4], y[:4])
        s1 = 6 * third_divided_difference(x[-4:], y[-4:])
    else:
        s0 = s1 = 0.0
    A[0, 0], A[0, 1], b[0] = -1 / h[0], 1 / h[0], s0
    A[n - 1, n - 2], A[n - 1, n - 1], b[n - 1] = -1 / h[-1], 1 / h[-1], s1
    return np.linalg.solve(A, b)


@dataclass
class Spline:
    x: np.ndarray
    y: np.ndarray
    M: np.ndarray = field(init=False)

    def __post_init__(self):
        self.M = np.zeros(2) if len(self.x) == 2 else fmm_second_derivatives(self.x, self.y)

    def __call__(self, t: float, derivative: int = 0) -> float:
        x, y, M = self.x, self.y, self.M
        if t < x[0] or t > x[-1]:  # linear extrapolation with the end slope
            k, t0 = (0, x[0]) if t < x[0] else (len(x) - 2, x[-1])
            slope = self._slope(t0, k)
            if derivative == 0:
                return (y[0] if t < x[0] else y[-1]) + (t - t0) * slope
            return slope if derivative == 1 else 0.0
        k = min(max(int(np.searchsorted(x, t, side="right")) - 1, 0), len(x) - 2)
        return self._piece(t, k, derivative)

    def _slope(self, t: float, k: int) -> float:
        return self._piece(t, k, 1)

    def _piece(self, t: float, k: int, derivative: int) -> float:
        x, y, M = self.x, self.y, self.M
        h = x[k + 1] - x[k]
        a, b = (x[k + 1] - t) / h, (t - x[k]) / h
        if derivative == 0:
            return a * y[k] + b * y[k + 1] + ((a ** 3 - a) * M[k] + (b ** 3 - b) * M[k + 1]) * h * h / 6
        if derivative == 1:
            return (y[k + 1] - y[k]) / h + (-(3 * a * a - 1) * M[k] + (3 * b * b - 1) * M[k + 1]) * h / 6
        return a * M[k] + b * M[k + 1]


def function_of(element: ET.Element):
    """A TransformAxis's function as a Python callable of its coordinate."""
    if element.tag == "Constant":
        value = numbers(element.find("value"), 1, "Constant")[0]
        return lambda q: value
    if element.tag == "LinearFunction":
        slope, intercept = numbers(element.find("coefficients"), 2, "LinearFunction")
        return lambda q: slope * q + intercept
    if element.tag == "SimmSpline":
        return Spline(np.array(numbers(element.find("x"), None, "x")), np.array(numbers(element.find("y"), None, "y")))
    raise ModelError(f"no evaluator for <{element.tag}>")


# ----------------------------------------------------------------------------------------------------
# Kinematics.

def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def body_fixed_xyz(angles) -> np.ndarray:
    ex, ey, ez = np.eye(3)
    return rotation(ex, angles[0]) @ rotation(ey, angles[1]) @ rotation(ez, angles[2])


def homogeneous(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = p
    return X


@dataclass
class Joint:
    kind: str
    parent: str
    child: str
    X_parent_P: np.ndarray
    X_child_C: np.ndarray
    axes: list = field(default_factory=list)       # [(vector, function, uses the coordinate)]
    coordinate: str | None = None


class Model:
    """The kinematic tree of a checked model: body poses in ground as functions of the coordinates."""

    def __init__(self, root: ET.Element):
        check_structure(root)
        self.root = root
        model = root.find("Model")
        bodies = {b.get("name") for b in model.find("BodySet/objects")}
        self.joints: dict[str, Joint] = {}
        for j in model.find("JointSet/objects"):
            frames = {f.get("name"): f for f in (j.find("frames") or [])}

            def end(socket):
                path = j.find(socket).text.strip()
                body = resolve_frame(path, frames, bodies, j.get("name"))
                if path in frames:
                    f = frames[path]
                    X = homogeneous(body_fixed_xyz(numbers(f.find("orientation"), 3, "orientation")),
                                    np.array(numbers(f.find("translation"), 3, "translation")))
                else:
                    X = np.eye(4)
                return body, X

            parent, X_pP = end("socket_parent_frame")
            child, X_cC = end("socket_child_frame")
            joint = Joint(j.tag, parent, child, X_pP, X_cC)
            coordinates = j.find("coordinates")
            if coordinates is not None and len(coordinates):
                joint.coordinate = coordinates[0].get("name")
            if j.tag == "CustomJoint":
                for a in j.find("SpatialTransform"):
                    f = next(c for c in a if c.tag in FUNCTION_PROPERTIES)
                    joint.axes.append((np.array(numbers(a.find("axis"), 3, "axis")), function_of(f),
                                       bool((a.find("coordinates").text or "").split())))
            elif j.tag != "WeldJoint":
                raise ModelError(f"this reader evaluates CustomJoint and WeldJoint only, not {j.tag}")
            self.joints[child] = joint

    def mobilizer(self, joint: Joint, q: float) -> np.ndarray:
        if joint.kind == "WeldJoint":
            return np.eye(4)
        values = [f(q) for _, f, _ in joint.axes]
        R = np.eye(3)
        for (v, _, _), value in zip(joint.axes[:3], values[:3]):
            R = R @ rotation(v, value)
        p = sum(value * (v / np.linalg.norm(v)) for (v, _, _), value in zip(joint.axes[3:], values[3:]))
        return homogeneous(R, p)

    def body_in_ground(self, body: str, q: float) -> np.ndarray:
        """X_G_body (metres) with the model's one coordinate at q."""
        if body == "ground":
            return np.eye(4)
        j = self.joints[body]
        return self.body_in_ground(j.parent, q) @ j.X_parent_P @ self.mobilizer(j, q) @ np.linalg.inv(j.X_child_C)


def rotation_angle(R: np.ndarray) -> float:
    c = (np.trace(R) - 1) / 2
    s = np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return math.atan2(s, c)


def read_mot(text: str) -> tuple[dict, list[str], np.ndarray]:
    """An OpenSim Storage (.mot/.sto) file: header keys, column names, the (rows, columns) data."""
    lines = text.splitlines()
    end = lines.index("endheader")
    header = {}
    for line in lines[1:end]:
        if "=" in line:
            key, value = line.split("=", 1)
            header[key.strip()] = value.strip()
    columns = lines[end + 1].split("\t")
    data = np.array([[float(v) for v in line.split("\t")] for line in lines[end + 2:] if line.strip()])
    if int(header["nRows"]) != len(data) or int(header["nColumns"]) != len(columns):
        raise ModelError(".mot: nRows/nColumns disagree with the data")
    if columns[0] != "time" or np.any(np.diff(data[:, 0]) <= 0):
        raise ModelError(".mot: the first column must be an increasing time")
    return header, columns, data
