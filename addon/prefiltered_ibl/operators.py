"""Analyze, Prefilter, Apply, Cancel, Restore (bpy operators).

Each long operator gathers plain values in the main thread (`prepare`), runs the native work
in a worker thread (jobs.Job) while a modal timer shows its progress in the status bar and
Esc or the panel's Cancel button stops it, then stores the results and edits the scene in the
main thread again (`finish`). In background mode (blender -b) there is no event loop, so
invoke and execute both run synchronously.
"""
import json
import math
import os

import bpy

from . import jobs
from . import lobes as lobes_mod
from . import paths
from . import pipeline
from . import rotation
from . import scene_setup
from . import world_source

# --- the native library, loaded once -------------------------------------------------------

_library = None
_library_error = None
_running = {"job": None, "label": ""}


class LibraryUnavailable(Exception):
    pass


def library():
    """The loaded native Library; raises LibraryUnavailable with a message the UI shows."""
    global _library, _library_error
    if _library is not None:
        return _library
    if _library_error is not None:
        raise LibraryUnavailable(_library_error)
    try:
        from . import native
    except Exception as e:  # native.py missing or broken: the install is incomplete
        _library_error = "the addon's native module cannot be imported (%s: %s)" % (type(e).__name__, e)
        raise LibraryUnavailable(_library_error)
    try:
        _library = native.load()
    except Exception as e:
        path = ""
        try:
            path = native.default_library_path()
        except Exception:
            pass
        text = error_text(e)
        if path and path in text:
            _library_error = "native library: " + text
        else:
            _library_error = "native library %s: %s" % (path or "(unknown path)", text)
        raise LibraryUnavailable(_library_error)
    return _library


def library_status():
    """(ok, text) for the panel; never raises."""
    try:
        lib = library()
    except LibraryUnavailable as e:
        return False, str(e)
    return True, "ibl %s" % getattr(lib, "version", "?")


def reset_library():
    global _library, _library_error
    _library = None
    _library_error = None


def error_text(e):
    msg = getattr(e, "message", None) or str(e) or type(e).__name__
    code = getattr(e, "code_name", None)
    return "%s (%s)" % (msg, code) if code else msg


def is_cancel(e):
    return any(c.__name__ == "Cancelled" for c in type(e).__mro__)


def running_job():
    """The job of the long operator in progress, or None.

    A job counts as running until its operator has stored the results in the main thread
    (`_cleanup`), not only until the worker thread ends: in between, the scene does not hold
    the results yet, so no other operator may start and a caller waiting on this sees the
    finished scene (the UI check once read the lamp in that gap)."""
    return _running["job"]


def _world(context):
    return getattr(context, "world", None) or context.scene.world


def blend_path():
    return bpy.data.filepath


def _needed_lobes(scene, settings):
    return lobes_mod.lobes_for_roughnesses(_roughness_values(scene, settings))


def _roughness_values(scene, settings):
    values = []
    if settings.include_scene_lobes:
        values.extend(scene_setup.scene_roughnesses(scene))
    for item in settings.extra_roughness.replace(";", ",").split(","):
        item = item.strip()
        if item:
            try:
                values.append(float(item))
            except ValueError:
                raise ValueError("Extra Roughness: '%s' is not a number" % item)
    return values


def _needed_ggx_lobes(scene, settings):
    """The Principled group's lobes: diffuse and the GGX levels of the same roughness values."""
    return lobes_mod.ggx_lobes_for_roughnesses(_roughness_values(scene, settings))


DFG_FILE = "dfg.exr"
# The Principled group's maps: of the residual when the analysis split off a small sun (the
# group adds it in closed form), else of the source; a folder of their own, with its manifest.
PRINCIPLED_FOLDER = "principled"
# A sun up to this half-angle is added in closed form (a disk by its representative point,
# scene_setup._sun_term); a wider light (forest.exr's bright sky patch, 7.9 degrees) stays in
# the maps. Measured against Cycles on metal spheres (docs/ggx.md): on sunrise.exr (0.35
# degrees) the closed form took roughness 0.6 from 30% to 5.5% and roughness 1 from 52% to 2%;
# on studio.exr's softbox (3.1 degrees) it took roughness 0.6 from 25% to 12.5% and 1 from
# 11.5% to 3.8%, but roughness 0.1 from 9.5% to 20.6% (a rectangle is not a disk).
ANALYTIC_SUN_MAX_HALF_ANGLE = math.radians(5.0)


def _analytic_sun(a):
    return bool(a.get("has_sun") and a.get("residual")) and float(a.get("half_angle", 1.0)) <= ANALYTIC_SUN_MAX_HALF_ANGLE


def _ensure_dfg(lib, folder):
    """The directional-albedo table in the maps folder (made once: it depends on nothing)."""
    path = os.path.join(folder, DFG_FILE)
    if not os.path.exists(path):
        lib.dfg_write(path, 32, overwrite=False)
    return path


# --- the operator base: prepare (main) -> work (thread) -> finish (main) ---------------------

class _JobOperator:
    # One undo step when the operator finishes (wm_operator_finished pushes it for a modal
    # operator too): Ctrl+Z after Apply undoes exactly the Apply.
    bl_options = {"REGISTER", "UNDO"}
    label = "job"
    # the result properties a failure clears, so an old result never stands beside a new error
    result_props = ()

    _job = None
    _timer = None
    _finish = None

    @classmethod
    def poll(cls, context):
        return _world(context) is not None and running_job() is None

    def prepare(self, context):
        """Returns (work(progress) -> result, finish(context, result) -> message)."""
        raise NotImplementedError

    def _fail(self, context, e):
        world = _world(context)
        if is_cancel(e):
            self.report({"WARNING"}, "%s cancelled" % self.label)
            if world is not None:
                world.prefiltered_ibl.last_message = "%s cancelled" % self.label
            return {"CANCELLED"}
        text = error_text(e)
        self.report({"ERROR"}, "%s: %s" % (self.label, text))
        if world is not None:
            st = world.prefiltered_ibl
            st.last_error = "%s: %s" % (self.label, text)
            st.last_message = ""
            for prop in self.result_props:
                setattr(st, prop, "")
        return {"CANCELLED"}

    def _done(self, context, result):
        try:
            message = self._finish(context, result)
        except Exception as e:
            return self._fail(context, e)
        world = _world(context)
        world.prefiltered_ibl.last_error = ""
        world.prefiltered_ibl.last_message = message
        self.report({"INFO"}, message)
        return {"FINISHED"}

    def execute(self, context):
        try:
            work, self._finish = self.prepare(context)
            result = jobs.Job(work, self.label).run_sync()
        except Exception as e:
            return self._fail(context, e)
        return self._done(context, result)

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            work, self._finish = self.prepare(context)
        except Exception as e:
            return self._fail(context, e)
        self._job = jobs.Job(work, self.label).start()
        _running["job"] = self._job
        _running["label"] = self.label
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 100)
        self._status(context)
        return {"RUNNING_MODAL"}

    def _status(self, context):
        pct = 100.0 * self._job.fraction
        context.window_manager.progress_update(pct)
        if context.workspace is not None:
            context.workspace.status_text_set("Prefiltered IBL: %s %.0f%%  (Esc to cancel)" % (self.label, pct))
        for area in context.screen.areas if context.screen else ():
            if area.type == "PROPERTIES":
                area.tag_redraw()

    def _cleanup(self, context):
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        _running["job"] = None
        for area in context.screen.areas if context.screen else ():
            if area.type == "PROPERTIES":
                area.tag_redraw()

    def cancel(self, context):
        # Blender calls this when it drops the modal handler without a last modal() call
        # (a file loaded or the window closed mid-job): stop the worker and release the
        # running slot, or no operator could start again until Blender restarts.
        if self._job is not None:
            self._job.cancel()
        self._cleanup(context)

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._job.cancel()
        if event.type != "TIMER" and not self._job.done:
            return {"PASS_THROUGH"}
        if not self._job.done:
            self._status(context)
            return {"RUNNING_MODAL"}
        self._cleanup(context)
        if self._job.error is not None:
            return self._fail(context, self._job.error)
        return self._done(context, self._job.result)


def user_strength(world, strength):
    """The Background strength the user set: Apply's sky scale (balance.py) taken out."""
    applied = world.prefiltered_ibl.applied() or {}
    k = applied.get("sky_scale", 1.0)
    return strength / k if k > 0 else strength


def _source(context):
    """(world, settings, lib, path, stages, strength, warnings) for the operators.

    A packed image is unpacked beside the .blend here (the panel only names it)."""
    world = _world(context)
    lib = library()
    src = scene_setup.source_for(world, blend_path(), unpack=True)
    strength = user_strength(world, src["strength"])
    return world, world.prefiltered_ibl, lib, src["path"], src["stages"], strength, list(src["warnings"])


PREVIEW_WIDTH = 256


def _maps_folder(lib, path, required):
    """The maps folder beside the .blend, or None if unsaved and not required."""
    if not blend_path():
        if required:
            raise paths.UnsavedBlendError("save the .blend first: the maps are written beside it, "
                                          "with relative paths")
        return None
    return paths.maps_dir(blend_path(), path, lib.file_content_hash(path))


def _store_analysis(settings, analysis, path, stages, strength, warnings):
    a = dict(analysis)
    rgba = a.pop("preview", None)
    if rgba is not None:
        scene_setup.set_preview(settings.id_data, rgba)
    a["source_path"] = path
    a["stages"] = stages
    a["strength"] = strength
    a["source_warnings"] = list(warnings)
    if a.get("has_sun"):
        d = rotation.map_to_world(stages, a["direction"])
        a["world_direction"] = list(d)
        settings.sun_world_direction = d
    settings.analysis_json = json.dumps(a)
    settings.analyzed = True
    return a


def _analysis_message(a):
    if not a.get("has_sun"):
        return "Analyze: no dominant light (%s)" % a.get("reason", "")
    d = a["world_direction"]
    el = math.degrees(math.asin(max(-1.0, min(1.0, d[2]))))
    az = math.degrees(math.atan2(d[1], d[0]))
    return "Analyze: sun at azimuth %.1f deg, elevation %.1f deg, %.2f deg across, %.0f%% of the light" % (
        az, el, math.degrees(2 * a["half_angle"]), 100 * a["share"])


class PREFILTEREDIBL_OT_analyze(_JobOperator, bpy.types.Operator):
    bl_idname = "prefiltered_ibl.analyze"
    bl_label = "Analyze"
    bl_description = "Find the map's dominant light: its direction, size and share of the light"
    label = "Analyze"

    result_props = ("analysis_json",)

    def prepare(self, context):
        world, settings, lib, path, stages, strength, warnings = _source(context)
        folder = _maps_folder(lib, path, required=False)
        sun_settings = pipeline.analysis_settings(settings.force_sun, settings.min_share)

        def work(progress):
            return pipeline.analyze(lib, path, folder, progress, sun_settings, PREVIEW_WIDTH)

        def finish(context, result):
            a = _store_analysis(settings, result, path, stages, strength, warnings)
            for w in warnings + a.get("warnings", []):
                self.report({"WARNING"}, w)
            return _analysis_message(a)
        return work, finish


def _prefilter_store(settings, result, path, lobes):
    blend = blend_path()
    r = {"hash": result["hash"], "source_path": path,
         "lobes": [l if isinstance(l, str) else float(l) for l in lobes],
         "maps": {k: paths.to_blender_relative(v, blend) for k, v in result["maps"].items()},
         "made": result["made"], "reused": result["reused"], "errors": result.get("errors", {})}
    settings.prefilter_json = json.dumps(r)
    return r


class PREFILTEREDIBL_OT_prefilter(_JobOperator, bpy.types.Operator):
    bl_idname = "prefiltered_ibl.prefilter"
    bl_label = "Prefilter"
    bl_description = ("Make the diffuse map and the Phong maps for the lobes the scene's materials use, "
                      "beside the .blend; maps of an unchanged input are reused")
    label = "Prefilter"
    result_props = ("prefilter_json",)

    def prepare(self, context):
        world, settings, lib, path, stages, strength, warnings = _source(context)
        folder = _maps_folder(lib, path, required=True)
        lobes = _needed_lobes(context.scene, settings)
        tol = settings.tolerance
        verify = settings.check_accuracy

        def work(progress):
            return pipeline.prefilter(lib, path, folder, lobes, tol, progress, verify)

        def finish(context, result):
            _prefilter_store(settings, result, path, lobes)
            return "Prefilter: %d maps made, %d reused (%s)" % (
                len(result["made"]), len(result["reused"]),
                ", ".join(lobes_mod.artist_name(n) for n in sorted(result["maps"])))
        return work, finish


class PREFILTEREDIBL_OT_apply(_JobOperator, bpy.types.Operator):
    bl_idname = "prefiltered_ibl.apply"
    bl_label = "Apply"
    bl_description = ("Residual world, Sun lamp, shadow-catcher ground, floor overlay and the "
                      "\"Prefiltered IBL\" node group (runs Analyze and Prefilter if needed)")
    label = "Apply"

    def prepare(self, context):
        world, settings, lib, path, stages, strength, warnings = _source(context)
        folder = _maps_folder(lib, path, required=True)
        lobes = _needed_lobes(context.scene, settings)
        tol = settings.tolerance
        verify = settings.check_accuracy
        sun_settings = pipeline.analysis_settings(settings.force_sun, settings.min_share)
        principled = bool(settings.principled_maps)
        ggx_lobes = _needed_ggx_lobes(context.scene, settings) if principled else []

        def work(progress):
            staged = jobs.StagedProgress(progress, [1, 4, 3] if principled else [1, 4])
            a = pipeline.analyze(lib, path, folder, staged.stage(0), sun_settings, PREVIEW_WIDTH)
            p = pipeline.prefilter(lib, path, folder, lobes, tol, staged.stage(1), verify)
            copy = pipeline.copy_source(path, folder)
            if principled:
                lit = a["residual"] if _analytic_sun(a) else path
                p["ggx"] = pipeline.prefilter(lib, lit, os.path.join(folder, PRINCIPLED_FOLDER),
                                              [l for l in ggx_lobes if l != lobes_mod.MIRROR], tol,
                                              staged.stage(2), verify)
                p["ggx"]["mirror"] = lit
                p["dfg"] = _ensure_dfg(lib, folder)
            return a, p, copy

        def finish(context, result):
            analysis, pre, copy = result
            scene = context.scene
            blend = blend_path()
            if settings.source == "FILE":
                scene_setup.ensure_world_environment(world, path, blend)
            # the world as it is now (a file source may have just made it)
            src = scene_setup.source_for(world, blend)
            user = user_strength(world, src["strength"])
            a = _store_analysis(settings, analysis, path, src["stages"], user, src["warnings"])
            _prefilter_store(settings, pre, path, lobes)
            before = settings.applied() or {}
            scene_setup._note(world, "user_strength", user)
            scene_setup._note(world, "share", float(a["share"]) if a.get("has_sun") else 0.0)
            # the world reads the maps folder only: the residual, or without a sun the copy
            scene_setup.apply_world(world, a["residual"] if a.get("has_sun") else copy, blend)
            if a.get("has_sun") and settings.sun_in_background:
                cam = scene_setup.load_image(copy, blend, reuse=before.get("camera_image"))
                scene_setup._note(world, "camera_image", cam.name)
                scene_setup.apply_camera_background(world, cam)
            else:
                scene_setup.remove_camera_background(world)
            lamp, lamp_messages = scene_setup.apply_sun(scene, world, a, src)
            scene_setup.apply_ground(scene, settings.ground_height)
            scene_setup.apply_overlay(scene, settings.ground_height, settings.show_floor_overlay)
            maps = dict(pre["maps"])
            if lobes_mod.MIRROR in lobes:
                maps["mirror"] = copy
            scene_setup.build_node_group(maps, src["stages"], user, blend,
                                         entries=pre.get("entries"))
            if principled:
                g = pre["ggx"]
                ggx_maps = dict(g["maps"])
                if lobes_mod.MIRROR in ggx_lobes:
                    ggx_maps["mirror"] = g["mirror"]
                sun = None
                if _analytic_sun(analysis):
                    sun = {"direction": tuple(scene_setup.sun_world_direction(src["stages"], tuple(a["direction"]))),
                           "irradiance": tuple(a["irradiance"]), "half_angle": float(a["half_angle"])}
                scene_setup.build_principled_group(ggx_maps, src["stages"], user, blend, pre["dfg"],
                                                   entries=g.get("entries"), sun=sun)
            scene_setup.apply_levels(world)
            for w in src["warnings"] + lamp_messages:
                self.report({"WARNING"}, w)
            parts = ["world uses the residual" if a.get("has_sun") else "no sun: the world shows the map's copy",
                     "Sun lamp" if a.get("has_sun") else "no lamp",
                     "ground at %.2f" % settings.ground_height,
                     "node group '%s' (%d maps)" % (scene_setup.GROUP_NAME, len(maps))]
            return "Apply: " + ", ".join(parts)
        return work, finish


class PREFILTEREDIBL_OT_cancel(bpy.types.Operator):
    bl_idname = "prefiltered_ibl.cancel"
    bl_label = "Cancel"
    bl_description = "Stop the running Analyze, Prefilter or Apply"

    @classmethod
    def poll(cls, context):
        return running_job() is not None

    def execute(self, context):
        job = running_job()
        if job is not None:
            job.cancel()
            if job.done:
                # its operator is gone without storing the results (an exception in modal()
                # drops the handler without cancel()): free the slot rather than grey out
                # every button until Blender restarts
                _running["job"] = None
        return {"FINISHED"}


class PREFILTEREDIBL_OT_restore(bpy.types.Operator):
    bl_idname = "prefiltered_ibl.restore"
    bl_label = "Restore"
    bl_description = "Put the original map back in the world and remove the lamp, ground and overlay"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _world(context) is not None and running_job() is None

    def execute(self, context):
        world = _world(context)
        kept_group = scene_setup.restore(context.scene, world)
        text = "Restored the original world"
        if kept_group:
            text += "; the node group '%s' is kept: materials use it" % scene_setup.GROUP_NAME
        world.prefiltered_ibl.last_error = ""
        world.prefiltered_ibl.last_message = text
        self.report({"INFO"}, text)
        return {"FINISHED"}


class PREFILTEREDIBL_OT_reload_library(bpy.types.Operator):
    bl_idname = "prefiltered_ibl.reload_library"
    bl_label = "Retry Loading"
    bl_description = "Try loading the native library again"

    def execute(self, context):
        reset_library()
        ok, text = library_status()
        self.report({"INFO"} if ok else {"ERROR"}, text)
        return {"FINISHED"} if ok else {"CANCELLED"}


CLASSES = (PREFILTEREDIBL_OT_analyze, PREFILTEREDIBL_OT_prefilter, PREFILTEREDIBL_OT_apply,
           PREFILTEREDIBL_OT_cancel, PREFILTEREDIBL_OT_restore, PREFILTEREDIBL_OT_reload_library)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    job = running_job()
    if job is not None:
        job.cancel()
        job.wait(5)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
    reset_library()
