# sisr_io - Blender add-on: File > Import > SISR motion (.sisr), File > Export > SISR (.sisr).
#
# Import decodes the chosen clip of a .sisr file (an archive, or a one-clip file), or a frame
# range of it, to the BVH text unsisrz writes, in a temporary file, and hands that to Blender's
# own BVH importer (io_anim_bvh) with the options it would take.  So the armature, its action,
# rotation mode, scale and frame rate are exactly what File > Import > BVH makes of the decoded
# file, by construction: a second importer of our own would only drift from Blender's in bone
# rolls, rest poses and rotation conversion.  Export runs Blender's BVH exporter into a
# temporary file and compresses it with the chosen bound.
#
# The library is reached through the sisr Python package (python/ in the sisr sources): the
# add-on's zip (`make blender-addon`) carries it, with libsisr.so, as sisr_io/sisr; without it
# an installed package (`pip install ./python`, `make install`) is used.

bl_info = {
    "name": "SISR motion (.sisr)",
    "author": "the sisr developers",
    "version": (0, 7, 0),
    "blender": (2, 93, 0),
    "location": "File > Import-Export",
    "description": "Import and export .sisr compressed motion capture (BVH) with bounded error",
    "category": "Import-Export",
}

import builtins
import os
import tempfile

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper, axis_conversion, orientation_helper

try:
    from . import sisr as sisrlib  # the copy the add-on's zip carries
except ImportError:
    import sisr as sisrlib  # an installed package


def _bvh_modules():
    """Blender's BVH importer and exporter (the io_anim_bvh add-on ships with Blender)."""
    from io_anim_bvh import export_bvh, import_bvh

    # Blender 3.4's importer opens files with mode 'rU', which Python 3.11 refuses (Debian's
    # Blender runs on the system's Python 3.11): give that module an open() that drops the U.
    if not getattr(import_bvh, "_sisr_open_fixed", False):
        import_bvh.open = lambda f, m="r", *a, **k: builtins.open(f, m.replace("U", ""), *a, **k)
        import_bvh._sisr_open_fixed = True
    return import_bvh, export_bvh


_clip_cache = {"path": None, "items": [("0", "(first clip)", "")]}


def _clip_items(self, context):
    """The clips of the selected file, for the Clip menu (read again when the file changes)."""
    path = bpy.path.abspath(self.filepath) if self.filepath else ""
    if path != _clip_cache["path"]:
        items = []
        try:
            with sisrlib.open(path) as a:
                for c in a:
                    items.append((str(c.index), c.name, f"{c.name}: {c.info.frames} frames"))
        except Exception:
            items = []
        _clip_cache["path"] = path
        _clip_cache["items"] = items or [("0", "(first clip)", "")]
    return _clip_cache["items"]


@orientation_helper(axis_forward="-Z", axis_up="Y")
class ImportSISR(bpy.types.Operator, ImportHelper):
    """Load a clip of a .sisr file (compressed BVH motion capture)"""

    bl_idname = "import_anim.sisr"
    bl_label = "Import SISR"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".sisr"
    filter_glob: StringProperty(default="*.sisr", options={"HIDDEN"})

    clip: EnumProperty(name="Clip", description="The clip of the archive to import", items=_clip_items)
    clip_name: StringProperty(name="Clip Path", default="",
                              description="The clip by its path in the archive (overrides Clip)")
    first_frame: IntProperty(name="First Frame", default=0, min=0,
                             description="First frame of the clip to import (0: its first)")
    frame_count: IntProperty(name="Frames", default=0, min=0,
                             description="Frames to import (0: to the end)")
    # Blender's BVH importer options, passed on unchanged
    target: EnumProperty(items=(("ARMATURE", "Armature", ""), ("OBJECT", "Object", "")),
                         name="Target", default="ARMATURE")
    global_scale: FloatProperty(name="Scale", min=0.0001, max=1000000.0, soft_min=0.001,
                                soft_max=100.0, default=1.0)
    frame_start: IntProperty(name="Start Frame", default=1,
                             description="Blender frame of the first imported frame")
    use_fps_scale: BoolProperty(name="Scale FPS", default=False)
    update_scene_fps: BoolProperty(name="Update Scene FPS", default=False)
    update_scene_duration: BoolProperty(name="Update Scene Duration", default=False)
    use_cyclic: BoolProperty(name="Loop", default=False)
    rotate_mode: EnumProperty(
        name="Rotation",
        items=(("QUATERNION", "Quaternion", ""), ("NATIVE", "Euler (Native)", ""),
               ("XYZ", "Euler (XYZ)", ""), ("XZY", "Euler (XZY)", ""),
               ("YXZ", "Euler (YXZ)", ""), ("YZX", "Euler (YZX)", ""),
               ("ZXY", "Euler (ZXY)", ""), ("ZYX", "Euler (ZYX)", "")),
        default="NATIVE")

    def execute(self, context):
        import_bvh, _ = _bvh_modules()
        path = bpy.path.abspath(self.filepath)
        try:
            with sisrlib.open(path) as a:
                clip = a[self.clip_name] if self.clip_name else a[int(self.clip or 0)]
                stop = None if self.frame_count == 0 else self.first_frame + self.frame_count
                with tempfile.TemporaryDirectory(prefix="sisr-blender-") as tmp:
                    # named after the clip: the importer names the armature and action so
                    base = os.path.splitext(os.path.basename(clip.name))[0] or "sisr"
                    bvh = os.path.join(tmp, base + ".bvh")
                    clip.decompress(bvh, self.first_frame, stop)
                    return import_bvh.load(
                        context, bvh, report=self.report, target=self.target,
                        rotate_mode=self.rotate_mode, global_scale=self.global_scale,
                        use_cyclic=self.use_cyclic, frame_start=self.frame_start,
                        global_matrix=axis_conversion(from_forward=self.axis_forward,
                                                      from_up=self.axis_up).to_4x4(),
                        use_fps_scale=self.use_fps_scale, update_scene_fps=self.update_scene_fps,
                        update_scene_duration=self.update_scene_duration)
        except (sisrlib.SisrError, KeyError, IndexError) as e:
            self.report({"ERROR"}, f"{os.path.basename(path)}: {e}")
            return {"CANCELLED"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        for p in ("clip", "clip_name", "first_frame", "frame_count", "target", "global_scale",
                  "rotate_mode", "axis_forward", "axis_up", "frame_start", "use_fps_scale",
                  "use_cyclic", "update_scene_fps", "update_scene_duration"):
            layout.prop(self, p)


class ExportSISR(bpy.types.Operator, ExportHelper):
    """Save the active armature's action as a .sisr file (compressed BVH) within a bound"""

    bl_idname = "export_anim.sisr"
    bl_label = "Export SISR"

    filename_ext = ".sisr"
    filter_glob: StringProperty(default="*.sisr", options={"HIDDEN"})

    bound: EnumProperty(
        name="Bound",
        items=(("PRESET", "Preset", "sisrz's preset bounds (Level)"),
               ("ANGLE", "Max Angle Error", "every rotation channel within Max Error degrees"),
               ("WORLD", "Max World Error", "every joint within Max Distance of its position"),
               ("LOSSLESS", "Lossless", "the exported BVH text byte for byte")),
        default="PRESET")
    level: IntProperty(name="Level", default=5, min=1, max=9,
                       description="1 (most exact) .. 9 (smallest)")
    max_error: FloatProperty(name="Max Error (deg)", default=0.1, min=1e-6, max=90.0)
    max_fk_error_cm: FloatProperty(name="Max Distance (cm)", default=1.0, min=1e-4,
                                   description="World-space bound; units guessed from the skeleton")
    # Blender's BVH exporter options, passed on unchanged
    global_scale: FloatProperty(name="Scale", min=0.0001, max=1000000.0, soft_min=0.001,
                                soft_max=100.0, default=1.0)
    frame_start: IntProperty(name="Start Frame", default=0)
    frame_end: IntProperty(name="End Frame", default=0)
    rotate_mode: EnumProperty(
        name="Rotation",
        items=(("NATIVE", "Euler (Native)", ""), ("XYZ", "Euler (XYZ)", ""),
               ("XZY", "Euler (XZY)", ""), ("YXZ", "Euler (YXZ)", ""),
               ("YZX", "Euler (YZX)", ""), ("ZXY", "Euler (ZXY)", ""),
               ("ZYX", "Euler (ZYX)", "")),
        default="NATIVE")
    root_transform_only: BoolProperty(name="Root Translation Only", default=False)

    @classmethod
    def poll(cls, context):
        obj = context.object
        return obj is not None and obj.type == "ARMATURE"

    def invoke(self, context, event):
        self.frame_start = context.scene.frame_start
        self.frame_end = context.scene.frame_end
        return super().invoke(context, event)

    def execute(self, context):
        _, export_bvh = _bvh_modules()
        if self.frame_start == 0 and self.frame_end == 0:
            self.frame_start = context.scene.frame_start
            self.frame_end = context.scene.frame_end
        out = bpy.path.abspath(self.filepath)
        opts = {}
        if self.bound == "PRESET":
            opts["level"] = self.level
        elif self.bound == "ANGLE":
            opts["max_error"] = self.max_error
        elif self.bound == "WORLD":
            opts["max_fk_error"] = f"{self.max_fk_error_cm!r}cm"
        else:
            opts["lossless"] = True
        with tempfile.TemporaryDirectory(prefix="sisr-blender-") as tmp:
            base = os.path.splitext(os.path.basename(out))[0] or "sisr"
            bvh = os.path.join(tmp, base + ".bvh")
            export_bvh.save(context, bvh, frame_start=self.frame_start, frame_end=self.frame_end,
                            global_scale=self.global_scale, rotate_mode=self.rotate_mode,
                            root_transform_only=self.root_transform_only)
            try:
                info = sisrlib.compress(bvh, out, **opts)
            except sisrlib.SisrError as e:
                self.report({"ERROR"}, f"{os.path.basename(out)}: {e}")
                return {"CANCELLED"}
        self.report({"INFO"}, f"{os.path.basename(out)}: {info.frames} frames, "
                              f"{info.ratio:.1f}:1")
        return {"FINISHED"}


def menu_import(self, context):
    self.layout.operator(ImportSISR.bl_idname, text="SISR motion (.sisr)")


def menu_export(self, context):
    self.layout.operator(ExportSISR.bl_idname, text="SISR motion (.sisr)")


CLASSES = (ImportSISR, ExportSISR)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)
    bpy.types.TOPBAR_MT_file_export.append(menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    bpy.types.TOPBAR_MT_file_export.remove(menu_export)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
