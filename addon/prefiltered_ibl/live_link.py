"""The Sun lamp bound live to the world's rotation, as drivers Blender evaluates without Python (bpy-free).

An Environment Texture looks the map up at m = f_k(... f_1(d)) for a world direction d
(rotation.py: the stages in the order they act, the node nearest the coordinates first, the
texture's own texture_mapping last). A sun at map direction m is therefore seen along
d = f_1^-1(... f_k^-1(m)). When every stage only rotates directions, each inverse is a
rotation that an Empty can hold: the lamp keeps m in its own frame and hangs from a chain of
Empties ("pivots"), the outermost for f_1^-1, the innermost for f_k^-1, so that

    lamp world matrix = P_1 . P_2 ... P_k . (lamp's local matrix).

Each pivot's rotation channels are driven by the stage's own sockets with the simple
expressions "var" or "-var", which Blender evaluates natively (no Python at render time,
so a farm that blocks scripts still follows them). The inverses, for Blender's Euler XYZ
(R = Rz . Ry . Rx, see rotation.euler_xyz):

  Mapping POINT / VECTOR / NORMAL, texture_mapping POINT / VECTOR / NORMAL:
      f(v) ~ R v (uniform scale drops out of a direction)  ->  f^-1 = R^T = Rx(-x) Ry(-y) Rz(-z),
      an Euler in mode ZYX (Z applied first) with angles (-x, -y, -z);
  Mapping TEXTURE, texture_mapping TEXTURE:  f(v) ~ R^T v  ->  f^-1 = R, Euler XYZ (x, y, z);
  Vector Rotate EULER_XYZ: f = R (invert: R^T)  ->  ZYX (-x, -y, -z) (invert: XYZ (x, y, z));
  Vector Rotate X/Y/Z_AXIS by angle a (invert: -a)  ->  Euler XYZ with -a (a) on that axis;
  Vector Rotate AXIS_ANGLE (axis k, angle a; invert -a)  ->  axis-angle (-a, k) ((a, k)).

A stage that moves or stretches directions (a Location on POINT or TEXTURE, a non-uniform
Scale, a Vector Rotate Center, an axis remapping, a linked socket) has no rotation for an
inverse: the plan then says why, and the lamp is placed once (rotation.map_to_world) instead.
"""
import math

from . import rotation

_EPS = 1e-9


class Channel:
    """One driven channel: pivot property `target` index `index` = sign * source[source_index]."""

    def __init__(self, target, index, source, source_index, sign):
        self.target, self.index = target, index
        self.source, self.source_index = source, source_index
        self.sign = sign

    @property
    def expression(self):
        return "var" if self.sign > 0 else "-var"

    def __repr__(self):
        return "Channel(%s[%d] = %s%s[%d])" % (self.target, self.index, "" if self.sign > 0 else "-",
                                              self.source, self.source_index)


class Pivot:
    """An Empty's rotation: mode "XYZ" | "ZYX" | "AXIS_ANGLE", its current values, its drivers."""

    def __init__(self, mode, values, channels, label):
        self.mode, self.values, self.channels, self.label = mode, tuple(values), channels, label

    def matrix(self):
        return pivot_matrix(self.mode, self.values)


def _escape(name):
    return name.replace("\\", "\\\\").replace('"', '\\"')


def socket_path(node, socket):
    """The data path, from the World, of a node's input socket default value."""
    return 'node_tree.nodes["%s"].inputs["%s"].default_value' % (_escape(node), _escape(socket))


def tex_mapping_path(node):
    return 'node_tree.nodes["%s"].texture_mapping.rotation' % _escape(node)


def _uniform(scale):
    """Equal and positive: a negative scale turns every direction around, which no rotation does."""
    s = [float(x) for x in scale]
    return all(abs(x - s[0]) <= 1e-6 * max(1.0, abs(s[0])) for x in s) and s[0] > _EPS


def _zero(v):
    return all(abs(float(x)) <= _EPS for x in v)


def _euler_pivot(rotation_values, inverse, source, label):
    """ZYX (-x,-y,-z) for the inverse of R; XYZ (x,y,z) for R itself."""
    r = [float(x) for x in rotation_values]
    if inverse:
        return Pivot("ZYX", [-x for x in r], [Channel("rotation_euler", i, source, i, -1) for i in range(3)],
                     label)
    return Pivot("XYZ", r, [Channel("rotation_euler", i, source, i, 1) for i in range(3)], label)


def plan(stages, env_node):
    """(pivots outermost first, None) or (None, reason) for the stages of rotation.py.

    env_node is the Environment Texture's name (its texture_mapping is the last stage).
    """
    pivots = []
    for st in stages:
        kind = st.get("kind")
        linked = st.get("linked", ())
        if kind in ("mapping", "tex_mapping"):
            typ = st.get("type", "POINT")
            name = st.get("node", env_node) if kind == "mapping" else env_node
            what = "the Mapping node '%s'" % name if kind == "mapping" else \
                "the texture mapping of '%s'" % env_node
            for socket in ("Rotation", "Location", "Scale"):
                if socket in linked:
                    return None, "the %s of %s is linked" % (socket, what)
            if not _uniform(st.get("scale", (1.0, 1.0, 1.0))):
                return None, "%s scales unevenly or by a negative amount" % what
            if typ in ("POINT", "TEXTURE") and not _zero(st.get("location", (0.0, 0.0, 0.0))):
                return None, "%s has a Location" % what
            if kind == "tex_mapping" and tuple(st.get("mapping", ("X", "Y", "Z"))) != ("X", "Y", "Z"):
                return None, "%s remaps axes" % what
            if typ not in ("POINT", "TEXTURE", "VECTOR", "NORMAL"):
                return None, "%s has the unknown type %s" % (what, typ)
            source = socket_path(name, "Rotation") if kind == "mapping" else tex_mapping_path(env_node)
            pivots.append(_euler_pivot(st.get("rotation", (0.0, 0.0, 0.0)), typ != "TEXTURE", source, what))
        elif kind == "vector_rotate":
            name = st.get("node", "?")
            what = "the Vector Rotate node '%s'" % name
            typ = st.get("type", "AXIS_ANGLE")
            inv = bool(st.get("invert", False))
            if not _zero(st.get("center", (0.0, 0.0, 0.0))) or "Center" in linked:
                return None, "%s has a Center" % what
            if typ == "EULER_XYZ":
                if "Rotation" in linked:
                    return None, "the Rotation of %s is linked" % what
                pivots.append(_euler_pivot(st.get("rotation", (0.0, 0.0, 0.0)), not inv,
                                           socket_path(name, "Rotation"), what))
                continue
            if "Angle" in linked:
                return None, "the Angle of %s is linked" % what
            sign = 1 if inv else -1  # the inverse turns back by the angle
            a = float(st.get("angle", 0.0))
            angle_src = socket_path(name, "Angle")
            axis_index = {"X_AXIS": 0, "Y_AXIS": 1, "Z_AXIS": 2}.get(typ)
            if axis_index is not None:
                values = [0.0, 0.0, 0.0]
                values[axis_index] = sign * a
                # a float socket: index 0 of the driver target is the value itself
                pivots.append(Pivot("XYZ", values, [Channel("rotation_euler", axis_index, angle_src, -1, sign)],
                                    what))
            elif typ == "AXIS_ANGLE":
                if "Axis" in linked:
                    return None, "the Axis of %s is linked" % what
                axis = [float(x) for x in st.get("axis", (0.0, 0.0, 1.0))]
                if rotation.norm(axis) == 0.0:
                    return None, "%s has a zero axis" % what
                chans = [Channel("rotation_axis_angle", 0, angle_src, -1, sign)]
                chans += [Channel("rotation_axis_angle", 1 + i, socket_path(name, "Axis"), i, 1) for i in range(3)]
                pivots.append(Pivot("AXIS_ANGLE", [sign * a] + axis, chans, what))
            else:
                return None, "%s has the unknown type %s" % (what, typ)
        else:
            return None, "an unknown stage %r" % kind
    return pivots, None


def pivot_matrix(mode, values):
    """The 3x3 rotation an Empty with this rotation mode and these values holds."""
    if mode == "AXIS_ANGLE":
        angle, axis = values[0], values[1:4]
        if rotation.norm(axis) == 0.0:
            return rotation.IDENTITY
        return rotation.axis_angle(axis, angle)
    x, y, z = values
    if mode == "XYZ":  # X applied first
        return rotation.mat_mul(rotation.rot_z(z), rotation.mat_mul(rotation.rot_y(y), rotation.rot_x(x)))
    if mode == "ZYX":  # Z applied first
        return rotation.mat_mul(rotation.rot_x(x), rotation.mat_mul(rotation.rot_y(y), rotation.rot_z(z)))
    raise ValueError("unknown rotation mode %r" % mode)


def chain_matrix(pivots):
    m = rotation.IDENTITY
    for p in pivots:
        m = rotation.mat_mul(m, p.matrix())
    return m


def world_direction(pivots, map_direction):
    """Where the chain carries a map direction (the lamp's sun direction in the world)."""
    return rotation.normalize(rotation.mat_vec(chain_matrix(pivots), map_direction))


def strength_expression(factor):
    """The lamp's energy from the Background's strength: var * factor (a simple expression)."""
    if not math.isfinite(factor):
        raise ValueError("the lamp's strength factor is not finite (%r)" % factor)
    return "var*%.9g" % factor
