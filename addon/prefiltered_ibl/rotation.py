"""Where an Environment Texture's map lands in the world, and the Sun lamp's rotation (bpy-free).

An Environment Texture looks the map up along a vector: the shading direction d (world frame,
Z up, away from the shaded point) passed through the Mapping / Vector Rotate nodes linked
before it, then through the node's own texture_mapping. Every stage below reproduces what
Cycles does (intern/cycles: TextureMapping::compute_transform, svm_mapping,
svm_node_vector_rotate; Euler angles are XYZ: R = Rz . Ry . Rx) and the tests check it by
rendering: the sun lamp built from `map_to_world` must land on the sun of the map.

Stages are plain dicts, made by the bpy side from the node tree:
  {"kind": "mapping", "type": "POINT"|"TEXTURE"|"VECTOR"|"NORMAL",
   "location": (x,y,z), "rotation": (x,y,z) radians, "scale": (x,y,z)}
  {"kind": "tex_mapping", same fields, plus "mapping": ("X","Y","Z") (each X/Y/Z/NONE)}
  {"kind": "vector_rotate", "type": "AXIS_ANGLE"|"X_AXIS"|"Y_AXIS"|"Z_AXIS"|"EULER_XYZ",
   "invert": bool, "center": (x,y,z), "axis": (x,y,z), "angle": radians, "rotation": (x,y,z)}
listed in the order they act on d (the node nearest the Texture Coordinate first, the
Environment Texture's own texture_mapping last).
The equirect lookup depends only on the vector's direction (atan2 and z / |v|).
"""
import math

IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


# --- small 3-vector and 3x3 helpers (row-major tuples) ---------------------------------------

def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = norm(a)
    if n == 0.0 or not math.isfinite(n):
        raise ValueError("cannot normalize %r" % (a,))
    return (a[0] / n, a[1] / n, a[2] / n)


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def mul(a, b):
    """Component-wise product."""
    return (a[0] * b[0], a[1] * b[1], a[2] * b[2])


def safe_div(a, b):
    """Cycles' safe_divide: 0 where the divisor is 0."""
    return tuple(x / y if y != 0.0 else 0.0 for x, y in zip(a, b))


def mat_vec(m, v):
    return tuple(dot(row, v) for row in m)


def mat_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def transpose(m):
    return tuple(tuple(m[j][i] for j in range(3)) for i in range(3))


def det(m):
    return dot(m[0], cross(m[1], m[2]))


def inverse(m):
    d = det(m)
    if abs(d) < 1e-30:
        raise ValueError("singular matrix")
    c0, c1, c2 = cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])
    # inverse = adjugate / det; the adjugate's columns are these cross products
    return tuple(tuple(c[i] / d for c in (c0, c1, c2)) for i in range(3))


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def euler_xyz(rotation):
    """Blender's XYZ Euler as a matrix: X applied first, R = Rz . Ry . Rx."""
    x, y, z = rotation
    return mat_mul(rot_z(z), mat_mul(rot_y(y), rot_x(x)))


def axis_angle(axis, angle):
    """Right-handed rotation by angle about axis (Rodrigues)."""
    k = normalize(axis)
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    x, y, z = k
    return ((t * x * x + c, t * x * y - s * z, t * x * z + s * y),
            (t * x * y + s * z, t * y * y + c, t * y * z - s * x),
            (t * x * z - s * y, t * y * z + s * x, t * z * z + c))


def angle_between(a, b):
    """Angle in radians between two non-zero vectors (accurate for small angles)."""
    a, b = normalize(a), normalize(b)
    return math.atan2(norm(cross(a, b)), dot(a, b))


# --- the stages ------------------------------------------------------------------------------

_AXIS_INDEX = {"X": 0, "Y": 1, "Z": 2}


def _tex_mapping_affine(stage):
    """(A, b) of an Environment Texture's texture_mapping: v -> A v + b."""
    kind = stage.get("type", "POINT")
    s = tuple(float(x) for x in stage.get("scale", (1.0, 1.0, 1.0)))
    if kind in ("TEXTURE", "NORMAL"):
        # Cycles keeps the matrix invertible
        s = tuple(math.copysign(max(abs(x), 1e-5), x) if x != 0.0 else 1e-5 for x in s)
    smat = ((s[0], 0.0, 0.0), (0.0, s[1], 0.0), (0.0, 0.0, s[2]))
    rmat = euler_xyz(stage.get("rotation", (0.0, 0.0, 0.0)))
    t = tuple(float(x) for x in stage.get("location", stage.get("translation", (0.0, 0.0, 0.0))))
    rs = mat_mul(rmat, smat)
    if kind == "POINT":
        a, b = rs, t
    elif kind == "TEXTURE":
        # inverse of (T R S): v -> (RS)^-1 (v - t)
        a = inverse(rs)
        b = scale(mat_vec(a, t), -1.0)
    elif kind == "VECTOR":
        a, b = rs, (0.0, 0.0, 0.0)
    elif kind == "NORMAL":
        a, b = transpose(inverse(rs)), (0.0, 0.0, 0.0)
    else:
        raise ValueError("unknown texture mapping type %r" % kind)
    # the axis remapping (mapping_x/y/z) acts first: row i picks input component mapping[i]
    mapping = stage.get("mapping", ("X", "Y", "Z"))
    mm = []
    for name in mapping:
        row = [0.0, 0.0, 0.0]
        if name in _AXIS_INDEX:
            row[_AXIS_INDEX[name]] = 1.0
        mm.append(tuple(row))
    mm = tuple(mm)
    return mat_mul(a, mm), b


def tex_mapping_affine(stage):
    """(A, b) of an Environment Texture's texture_mapping stage: v -> A v + b (rows of A)."""
    return _tex_mapping_affine(stage)


def apply_stage(stage, v):
    """The vector after one stage (see the module docstring for the stage dicts)."""
    kind = stage["kind"]
    if kind == "tex_mapping":
        a, b = _tex_mapping_affine(stage)
        return add(mat_vec(a, v), b)
    if kind == "mapping":
        typ = stage.get("type", "POINT")
        r = euler_xyz(stage.get("rotation", (0.0, 0.0, 0.0)))
        s = tuple(float(x) for x in stage.get("scale", (1.0, 1.0, 1.0)))
        loc = tuple(float(x) for x in stage.get("location", (0.0, 0.0, 0.0)))
        if typ == "POINT":
            return add(mat_vec(r, mul(v, s)), loc)
        if typ == "TEXTURE":
            return safe_div(mat_vec(transpose(r), sub(v, loc)), s)
        if typ == "VECTOR":
            return mat_vec(r, mul(v, s))
        if typ == "NORMAL":
            w = mat_vec(r, safe_div(v, s))
            n = norm(w)
            return scale(w, 1.0 / n) if n > 0 else (0.0, 0.0, 0.0)
        raise ValueError("unknown Mapping type %r" % typ)
    if kind == "vector_rotate":
        typ = stage.get("type", "AXIS_ANGLE")
        invert = bool(stage.get("invert", False))
        c = tuple(float(x) for x in stage.get("center", (0.0, 0.0, 0.0)))
        p = sub(v, c)
        if typ == "EULER_XYZ":
            r = euler_xyz(stage.get("rotation", (0.0, 0.0, 0.0)))
            if invert:
                r = transpose(r)
        else:
            axis = {"X_AXIS": (1.0, 0.0, 0.0), "Y_AXIS": (0.0, 1.0, 0.0),
                    "Z_AXIS": (0.0, 0.0, 1.0)}.get(typ)
            if axis is None:
                if typ != "AXIS_ANGLE":
                    raise ValueError("unknown Vector Rotate type %r" % typ)
                axis = tuple(float(x) for x in stage.get("axis", (0.0, 0.0, 1.0)))
                if norm(axis) == 0.0:
                    return v  # Cycles returns the vector unchanged for a zero axis
            angle = float(stage.get("angle", 0.0))
            r = axis_angle(axis, -angle if invert else angle)
        return add(mat_vec(r, p), c)
    raise ValueError("unknown stage kind %r" % kind)


def world_to_map(stages, d):
    """The map direction (unit) that the world direction d looks up."""
    v = tuple(float(x) for x in d)
    for st in stages:
        v = apply_stage(st, v)
    return normalize(v)


def _linear_guess(stages, m):
    """Invert the linear parts of the stages (translations dropped): a first guess."""
    v = tuple(m)
    for st in reversed(stages):
        kind = st["kind"]
        if kind == "tex_mapping":
            a, _ = _tex_mapping_affine(st)
            try:
                v = mat_vec(inverse(a), v)
            except ValueError:
                pass
        elif kind == "mapping":
            r = euler_xyz(st.get("rotation", (0.0, 0.0, 0.0)))
            s = tuple(float(x) for x in st.get("scale", (1.0, 1.0, 1.0)))
            typ = st.get("type", "POINT")
            if typ in ("POINT", "VECTOR"):
                v = safe_div(mat_vec(transpose(r), v), s)
            elif typ == "TEXTURE":
                v = mat_vec(r, mul(v, s))
            else:  # NORMAL
                v = mul(mat_vec(transpose(r), v), s)
        elif kind == "vector_rotate":
            inv = dict(st)
            inv["invert"] = not st.get("invert", False)
            inv["center"] = (0.0, 0.0, 0.0)
            v = apply_stage(inv, v)
    try:
        return normalize(v)
    except ValueError:
        return tuple(m)


def _tangent_frame(n):
    """Two unit vectors orthogonal to unit n (Duff et al. 2017)."""
    sign = math.copysign(1.0, n[2])
    a = -1.0 / (sign + n[2])
    b = n[0] * n[1] * a
    return ((1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]),
            (b, sign + n[1] * n[1] * a, -n[1]))


def map_to_world(stages, m, tolerance=1e-10, max_iterations=50):
    """The world direction d (unit) whose lookup lands on map direction m: world_to_map(d) = m.

    Exact inverse for rotations; for scale and translation, Gauss-Newton on the sphere from
    the inverse of the linear parts. Raises ValueError if no such direction is found.
    """
    m = normalize(m)
    if not stages:
        return m
    d = _linear_guess(stages, m)
    # minimise the tangential error of world_to_map(d) against m over d on the sphere
    tm1, tm2 = _tangent_frame(m)

    def residual(x):
        f = world_to_map(stages, x)
        return (dot(f, tm1), dot(f, tm2)), dot(f, m)

    for _ in range(max_iterations):
        (r1, r2), along = residual(d)
        if along > 0 and r1 * r1 + r2 * r2 < tolerance * tolerance:
            return d
        t1, t2 = _tangent_frame(d)
        h = 1e-6
        j = []
        for t in (t1, t2):
            (p1, p2), _ = residual(normalize(add(d, scale(t, h))))
            (q1, q2), _ = residual(normalize(sub(d, scale(t, h))))
            j.append(((p1 - q1) / (2 * h), (p2 - q2) / (2 * h)))
        # j[k] = d(residual)/d(step along t_k); solve J s = -r (2x2)
        a11, a21 = j[0]
        a12, a22 = j[1]
        dt = a11 * a22 - a12 * a21
        if abs(dt) < 1e-14:
            break
        s1 = (-r1 * a22 + r2 * a12) / dt
        s2 = (-a11 * r2 + a21 * r1) / dt
        if along <= 0:  # on the wrong side: flip and retry
            d = scale(d, -1.0)
            continue
        step = add(scale(t1, s1), scale(t2, s2))
        ln = norm(step)
        if ln > 0.5:
            step = scale(step, 0.5 / ln)
        d = normalize(add(d, step))
    (r1, r2), along = residual(d)
    if along > 0 and r1 * r1 + r2 * r2 < 1e-12:
        return d
    raise ValueError("the world's texture mapping has no direction that looks up %r" % (m,))


# --- the Sun lamp ----------------------------------------------------------------------------

def sun_lamp_euler(direction):
    """XYZ Euler of a Sun lamp whose light travels against `direction` (toward the sun).

    A Blender lamp shines along its local -Z, so its local +Z must point at the sun.
    Euler (0, theta, phi): Rz(phi) Ry(theta) takes +Z to (sin t cos p, sin t sin p, cos t).
    """
    x, y, z = normalize(direction)
    theta = math.acos(max(-1.0, min(1.0, z)))
    phi = math.atan2(y, x) if (x != 0.0 or y != 0.0) else 0.0
    return (0.0, theta, phi)


def lamp_direction(euler):
    """The direction toward the light of a lamp with this XYZ Euler: its local +Z in world."""
    r = euler_xyz(euler)
    return (r[0][2], r[1][2], r[2][2])
