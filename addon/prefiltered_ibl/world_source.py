"""Find the Environment Texture that lights a world, from plain data (bpy-free).

The bpy side describes a world's node tree as a dict (see `describe` in scene_setup.py):
  {"nodes": {NAME: {"type": "OUTPUT_WORLD" | "BACKGROUND" | "TEX_ENVIRONMENT" | "MAPPING" |
                             "VECT_ROTATE" | "TEX_COORD" | ...,
                    "is_active_output": bool,             # OUTPUT_WORLD
                    "target": "ALL" | "CYCLES" | "EEVEE", # OUTPUT_WORLD
                    "image": {"name", "filepath"} | None, # TEX_ENVIRONMENT (filepath absolute)
                    "projection": "EQUIRECTANGULAR",      # TEX_ENVIRONMENT
                    "tex_mapping": {type, location, rotation, scale, mapping}, # TEX_ENVIRONMENT
                    "vector_type": ..., "invert": ..., "rotation_type": ...,
                    "inputs": {SOCKET_NAME: default value}}},
   "links": [[FROM_NODE, FROM_SOCKET, TO_NODE, TO_SOCKET], ...]}
`find_environment` returns where the map is, the stages its lookup vector passes through
(for rotation.map_to_world) and the Background's strength.
"""

SHADER_PASS = {"MIX_SHADER", "ADD_SHADER"}
TEXCOORD_OK = {"Generated", "Object"}


class SourceError(Exception):
    """The world has no usable Environment Texture (the message says why)."""


def _links_into(graph, node, socket=None):
    out = []
    for fn, fs, tn, ts in graph.get("links", ()):
        if tn == node and (socket is None or ts == socket):
            out.append((fn, fs))
    return out


def active_output(graph):
    nodes = graph.get("nodes", {})
    outs = [n for n, d in nodes.items() if d.get("type") == "OUTPUT_WORLD"]
    if not outs:
        return None
    active = [n for n in outs if nodes[n].get("is_active_output")]
    # Prefer the active output that Cycles uses (ALL or CYCLES)
    for pool in (active, outs):
        for n in sorted(pool):
            if nodes[n].get("target", "ALL") in ("ALL", "CYCLES"):
                return n
    return sorted(outs)[0]


def find_environment(graph):
    """{"env_node", "background_node", "image", "stages", "strength", "warnings"}.

    Raises SourceError if there is no World Output, no Background, or no Environment Texture
    with an image feeding the Background's colour.
    """
    nodes = graph.get("nodes", {})
    warnings = []
    out = active_output(graph)
    if out is None:
        raise SourceError("the world has no World Output node")
    # Shader path: output -> (Mix/Add Shader)* -> Background
    backgrounds = []
    queue = [fn for fn, _ in _links_into(graph, out, "Surface")]
    seen = set()
    while queue:
        n = queue.pop(0)
        if n in seen:
            continue
        seen.add(n)
        t = nodes.get(n, {}).get("type")
        if t == "BACKGROUND":
            backgrounds.append(n)
        elif t in SHADER_PASS:
            queue.extend(fn for fn, _ in _links_into(graph, n))
    if not backgrounds:
        raise SourceError("the world's output has no Background shader")
    if len(backgrounds) > 1:
        warnings.append("the world mixes %d Background shaders; using '%s'" % (len(backgrounds), backgrounds[0]))
    bg = backgrounds[0]
    strength = nodes[bg].get("inputs", {}).get("Strength", 1.0)
    if _links_into(graph, bg, "Strength"):
        warnings.append("the Background's Strength is linked; using its value %g" % strength)
    # Colour path: Background.Color <- (anything)* <- Environment Texture
    env = None
    queue = [(fn, 0) for fn, _ in _links_into(graph, bg, "Color")]
    seen = set()
    while queue:
        n, depth = queue.pop(0)
        if n in seen:
            continue
        seen.add(n)
        t = nodes.get(n, {}).get("type")
        if t == "TEX_ENVIRONMENT":
            env = n
            if depth > 0:
                warnings.append("nodes between the Environment Texture '%s' and the Background are ignored" % n)
            break
        queue.extend((fn, depth + 1) for fn, _ in _links_into(graph, n))
    if env is None:
        raise SourceError("no Environment Texture feeds the world's Background colour")
    ed = nodes[env]
    image = ed.get("image")
    if not image:
        raise SourceError("the Environment Texture '%s' has no image" % env)
    if ed.get("projection", "EQUIRECTANGULAR") != "EQUIRECTANGULAR":
        raise SourceError("the Environment Texture '%s' is not equirectangular" % env)
    stages = vector_stages(graph, env, warnings)
    tm = ed.get("tex_mapping")
    if tm:
        st = dict(tm)
        st["kind"] = "tex_mapping"
        stages.append(st)
    return {"env_node": env, "background_node": bg, "image": image, "stages": stages,
            "strength": float(strength), "strength_linked": bool(_links_into(graph, bg, "Strength")),
            "warnings": warnings}


def vector_stages(graph, env, warnings):
    """The Mapping / Vector Rotate stages before `env`, nearest the coordinates first."""
    nodes = graph.get("nodes", {})
    stages = []
    current = env
    socket = "Vector"
    for _ in range(64):
        links = _links_into(graph, current, socket)
        if not links:
            if current != env:
                warnings.append("the Vector input of '%s' is not linked: every direction looks up "
                                "the same texel" % current)
            break
        fn, fs = links[0]
        d = nodes.get(fn, {})
        t = d.get("type")
        ins = d.get("inputs", {})
        if t == "TEX_COORD":
            if fs not in TEXCOORD_OK:
                warnings.append("Texture Coordinate output '%s' is not a direction; treated as one" % fs)
            break
        if t == "MAPPING":
            linked = [name for name in ("Location", "Rotation", "Scale") if _links_into(graph, fn, name)]
            for name in linked:
                warnings.append("'%s' of the Mapping node '%s' is linked; using its value" % (name, fn))
            stages.append({"kind": "mapping", "type": d.get("vector_type", "POINT"),
                           "location": tuple(ins.get("Location", (0.0, 0.0, 0.0))),
                           "rotation": tuple(ins.get("Rotation", (0.0, 0.0, 0.0))),
                           "scale": tuple(ins.get("Scale", (1.0, 1.0, 1.0))),
                           "node": fn, "linked": linked})
        elif t == "VECT_ROTATE":
            linked = [name for name in ("Center", "Axis", "Angle", "Rotation") if _links_into(graph, fn, name)]
            for name in linked:
                warnings.append("'%s' of the Vector Rotate node '%s' is linked; using its value" % (name, fn))
            stages.append({"kind": "vector_rotate", "type": d.get("rotation_type", "AXIS_ANGLE"),
                           "invert": bool(d.get("invert", False)),
                           "center": tuple(ins.get("Center", (0.0, 0.0, 0.0))),
                           "axis": tuple(ins.get("Axis", (0.0, 0.0, 1.0))),
                           "angle": float(ins.get("Angle", 0.0)),
                           "rotation": tuple(ins.get("Rotation", (0.0, 0.0, 0.0))),
                           "node": fn, "linked": linked})
        elif t == "REROUTE":
            pass
        else:
            warnings.append("node '%s' (%s) before the Environment Texture is not understood; "
                            "the sun direction ignores it" % (fn, t))
            break
        current = fn
        socket = "Vector" if t != "REROUTE" else "Input"
    stages.reverse()
    return stages
