"""Runs inside Blender WITH a window (under Xvfb): the threaded path that background mode skips.

    xvfb-run blender --factory-startup SCENE.blend --python blender_ui_checks.py -- JOB.json

A timer drives the UI like a user: the Cube is moved (one undo step, as a drag makes), then
Apply with INVOKE_DEFAULT in the Properties editor (World tab) must return RUNNING_MODAL, run
in a worker thread while the UI's timers keep firing, and finish with the lamp made; Ctrl+Z,
pressed as a key (Window.event_simulate, Blender started with --enable-event-simulate), must
undo exactly the Apply and keep the move, Ctrl+Shift+Z bring the Apply back; then a slow
Prefilter is cancelled from the panel's Cancel operator and must leave no file behind.
Writes OUT/results.json like blender_addon_checks.py and OUT/panel.png, a screenshot of the
panel.
"""
import json
import os
import sys
import time
import traceback

import addon_utils
import bpy

JOB = json.load(open(sys.argv[sys.argv.index("--") + 1]))
OUT = JOB["out"]
CHECKS = []
state = {"step": "setup", "ticks": 0, "t0": time.monotonic()}


def check(name, ok, value=None, limit=None, detail=""):
    CHECKS.append({"name": name, "ok": bool(ok), "value": value, "limit": limit, "detail": detail})
    print("%s %s %s %s" % ("PASS" if ok else "FAIL", name, value, detail), flush=True)


def finish(code=0):
    with open(os.path.join(OUT, "results.json"), "w") as f:
        json.dump({"case": "ui", "checks": CHECKS}, f, indent=2, default=str)
    os._exit(code)


def props_area():
    win = bpy.context.window_manager.windows[0]
    big = max(win.screen.areas, key=lambda a: a.width * a.height)
    return win, big


def override():
    win, area = props_area()
    region = next(r for r in area.regions if r.type == "WINDOW")
    return bpy.context.temp_override(window=win, screen=win.screen, area=area, region=region)


def world_settings():
    return bpy.context.scene.world.prefiltered_ibl


def tick():
    try:
        return step()
    except Exception:
        check("no exception", False, detail=traceback.format_exc()[-2000:])
        finish(1)


def step():
    s = state["step"]
    if s != "setup":
        from prefiltered_ibl import operators
    if s == "setup":
        # the factory layout's own Properties editor, before the test turns another area into one
        win = bpy.context.window_manager.windows[0]
        props = [a for a in win.screen.areas if a.type == "PROPERTIES"]
        state["default_width"] = props[0].width if props else None
        state["window_width"] = win.width
        bpy.ops.preferences.addon_install(filepath=JOB["zip"], overwrite=True)
        addon_utils.enable("prefiltered_ibl", default_set=True)
        scene = bpy.context.scene
        world = bpy.data.worlds.new("hdri")
        scene.world = world
        world.use_nodes = True
        nt = world.node_tree
        nt.nodes.clear()
        env = nt.nodes.new("ShaderNodeTexEnvironment")
        env.image = bpy.data.images.load(JOB["map"])
        bg = nt.nodes.new("ShaderNodeBackground")
        out = nt.nodes.new("ShaderNodeOutputWorld")
        nt.links.new(env.outputs["Color"], bg.inputs["Color"])
        nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
        bpy.ops.wm.save_mainfile()
        bpy.ops.ed.undo_push(message="set up")
        bpy.data.objects["Cube"].location.x = 2.0
        bpy.ops.ed.undo_push(message="Move")
        # the largest area becomes a Properties editor on the World tab
        win, area = props_area()
        area.type = "PROPERTIES"
        state["step"] = "tab"
        return 0.5
    if s == "tab":  # the editor's tabs exist once it has been drawn
        win, area = props_area()
        area.spaces[0].context = "WORLD"
        state["step"] = "apply"
        return 0.5
    if s == "apply":
        with override():
            res = bpy.ops.prefiltered_ibl.apply("INVOKE_DEFAULT")
        check("Apply (INVOKE_DEFAULT) runs modal", res == {"RUNNING_MODAL"}, value=sorted(res))
        state["job"] = operators.running_job()
        check("a worker job is running", state["job"] is not None)
        state["ticks"] = 0
        state["step"] = "apply_wait"
        return 0.05
    if s == "apply_wait":
        state["ticks"] += 1
        job = state["job"]
        if operators.running_job() is not None:
            if time.monotonic() - state["t0"] > 240:
                check("Apply finishes", False, detail="timeout")
                finish(1)
            return 0.05
        check("UI stayed live during Apply (timer ticks while the worker ran)", state["ticks"] >= 3,
              value=state["ticks"])
        check("Apply finished without error", job.error is None and not world_settings().last_error,
              detail=world_settings().last_message or world_settings().last_error)
        check("Sun lamp made", bpy.data.objects.get("IBL Sun") is not None)
        check("progress reached 1", job.fraction >= 0.999, value=job.fraction)
        state["step"] = "undo_press"
        return 0.3
    if s in ("undo_press", "redo_press"):
        win, area = props_area()
        x, y = area.x + area.width // 2, area.y + area.height // 2
        win.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
        win.event_simulate(type="Z", value="PRESS", x=x, y=y, ctrl=True, shift=(s == "redo_press"))
        win.event_simulate(type="Z", value="RELEASE", x=x, y=y, ctrl=True, shift=(s == "redo_press"))
        state["step"] = "undo_check" if s == "undo_press" else "redo_check"
        return 0.5
    if s == "undo_check":
        cube = bpy.data.objects["Cube"]
        check("Ctrl+Z after Apply undoes exactly the Apply (the move stays)",
              bpy.data.objects.get("IBL Sun") is None and bpy.data.objects.get("IBL Ground") is None
              and abs(cube.location.x - 2.0) < 1e-9 and not world_settings().residual_image,
              detail="lamp %s, cube x %.3f" % (bpy.data.objects.get("IBL Sun"), cube.location.x))
        state["step"] = "redo_press"
        return 0.1
    if s == "redo_check":
        cube = bpy.data.objects["Cube"]
        check("Ctrl+Shift+Z brings the Apply back", bpy.data.objects.get("IBL Sun") is not None
              and abs(cube.location.x - 2.0) < 1e-9 and bool(world_settings().residual_image),
              detail="cube x %.3f" % cube.location.x)
        # a slow Prefilter (tight tolerance, new lobes), cancelled from the panel's button
        s_ = world_settings()
        s_.tolerance = 0.0002
        s_.extra_roughness = "0.12, 0.2"
        state["folder_before"] = sorted(os.listdir(os.path.dirname(bpy.path.abspath(
            json.loads(s_.prefilter_json)["maps"]["diffuse"]))))
        with override():
            res = bpy.ops.prefiltered_ibl.prefilter("INVOKE_DEFAULT")
        check("Prefilter (INVOKE_DEFAULT) runs modal", res == {"RUNNING_MODAL"}, value=sorted(res))
        state["job"] = operators.running_job()
        state["step"] = "cancel"
        return 0.3
    if s == "cancel":
        job = state["job"]
        if job is not None and job.fraction <= 0.0 and not job.done:
            return 0.05
        with override():
            bpy.ops.prefiltered_ibl.cancel()
        state["step"] = "cancel_wait"
        state["t1"] = time.monotonic()
        return 0.05
    if s == "cancel_wait":
        job = state["job"]
        trace = state.setdefault("trace", [])
        if not trace or trace[-1][1] != round(job.fraction, 4):
            trace.append((round(time.monotonic() - state["t1"], 2), round(job.fraction, 4)))
        if operators.running_job() is not None:
            if time.monotonic() - state["t1"] > 60:
                check("cancel stops the job", False, detail="still running after 60 s")
                finish(1)
            return 0.05
        took = time.monotonic() - state["t1"]
        check("Cancel stops the Prefilter", job is not None and operators.is_cancel(job.error),
              value=round(took, 3), detail="seconds from Cancel to the end; %r; (seconds, fraction) %s" % (
                  job and job.error, state.get("trace", [])[:12]))
        s_ = world_settings()
        folder = os.path.dirname(bpy.path.abspath(json.loads(s_.prefilter_json)["maps"]["diffuse"]))
        check("a cancelled Prefilter leaves the folder as it was",
              sorted(os.listdir(folder)) == state["folder_before"], detail=str(sorted(os.listdir(folder))))
        check("panel reports the cancel", "cancelled" in s_.last_message, detail=s_.last_message)
        s_.tolerance = 0.005
        s_.extra_roughness = "0.5"
        bpy.ops.wm.save_mainfile()
        # a file opened mid-job drops the modal handler without a last modal() call: the
        # operator's cancel() must stop the worker and free the slot, or every button stays
        # greyed out until Blender restarts
        s_.tolerance = 0.0002
        s_.extra_roughness = "0.13, 0.21"
        with override():
            res = bpy.ops.prefiltered_ibl.prefilter("INVOKE_DEFAULT")
        state["job"] = operators.running_job()
        check("a second Prefilter runs modal", res == {"RUNNING_MODAL"} and state["job"] is not None,
              value=sorted(res))
        state["step"] = "reload"
        return 0.3
    if s == "reload":
        job = state["job"]
        bpy.ops.wm.open_mainfile(filepath=bpy.data.filepath)
        check("opening a file mid-job frees the running slot", operators.running_job() is None,
              detail="job done %s" % job.done)
        check("the dropped job is cancelled", job.cancelled or job.done)
        ok = job.wait(60)
        check("the dropped job's worker ends", ok)
        state["step"] = "shot"
        return 0.5
    if s == "shot":
        width_checks()
        win, area = props_area()
        with bpy.context.temp_override(window=win, screen=win.screen, area=area):
            bpy.ops.screen.screenshot_area(filepath=os.path.join(OUT, "panel.png"))
        check("panel screenshot", os.path.isfile(os.path.join(OUT, "panel.png")))
        finish(0 if all(c["ok"] for c in CHECKS) else 1)
    return None


class Recorder:
    """Records what the panels draw: each label's text and the column it lands in (a property
    split's left 40% for the key, its right 60% for the value, else the whole width)."""

    def __init__(self, out, where="full"):
        self.out, self.where = out, where

    def _child(self, *a, **k):
        return Recorder(self.out, self.where)

    row = column = box = column_flow = grid_flow = _child

    def split(self, factor=0.5, **k):
        return _Split(self.out, factor)

    def label(self, text="", icon="NONE", **k):
        self.out.append((text, self.where, icon != "NONE"))

    def prop(self, *a, **k):
        pass

    def operator(self, *a, **k):
        return type("Props", (), {})()

    def separator(self, **k):
        pass

    def template_icon(self, *a, **k):
        pass


class _Split(Recorder):
    def __init__(self, out, factor):
        super().__init__(out, "split")
        self.factor, self.n = factor, 0

    def _child(self, *a, **k):
        self.n += 1
        return Recorder(self.out, ("key", self.factor) if self.n == 1 else ("value", self.factor))

    row = column = _child

    def label(self, text="", icon="NONE", **k):
        self.n += 1
        self.out.append((text, ("key", self.factor) if self.n == 1 else ("value", self.factor), icon != "NONE"))


def width_checks():
    """Every line the panels draw fits the factory layout's Properties editor, in pixels (blf
    with the UI's label font and size)."""
    import blf
    from prefiltered_ibl import panels
    width = state.get("default_width")
    check("the factory layout has a Properties editor", width is not None,
          detail="window %s px wide" % state.get("window_width"))
    if width is None:
        return
    prefs = bpy.context.preferences
    scale = prefs.system.ui_scale
    unit = 20.0 * scale  # Blender's UI unit
    points = prefs.ui_styles[0].widget_label.points
    blf.size(0, points * scale)  # 3.4 takes the size alone (dpi is deprecated there)
    lines = []
    ctx = type("Ctx", (), {"scene": bpy.context.scene, "world": bpy.context.scene.world})()
    for cls in panels.CLASSES:
        cls.draw(type("Self", (), {"layout": Recorder(lines)})(), ctx)
    # the region less the panel's margins and the sub-panel's indent; a key or value has its
    # share of the split less half a unit of padding; an icon takes a unit
    usable = width - 2.5 * unit
    worst = (0.0, "")
    too_wide = []
    for text, column, icon in lines:
        if column == "full" or column == "split":
            room = usable
        else:
            kind, factor = column
            room = usable * (factor if kind == "key" else 1 - factor) - 0.5 * unit
        room -= unit if icon else 0
        w = blf.dimensions(0, text)[0]
        if w / max(room, 1.0) > worst[0]:
            worst = (w / max(room, 1.0), text)
        if w > room:
            too_wide.append("%r %.0f > %.0f px" % (text, w, room))
    check("every panel line fits the factory layout's Properties editor (%d px)" % width, not too_wide,
          value=round(worst[0], 3), detail="widest %r; %s" % (worst[1], "; ".join(too_wide)[:400]))


bpy.app.timers.register(tick, first_interval=1.0, persistent=True)
