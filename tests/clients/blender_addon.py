# tests/clients/blender_addon.py - the sisr_io add-on in Blender, headless (make test-clients).
#
#   BLENDER_USER_SCRIPTS=DIR blender -b --factory-startup --python-exit-code 2 \
#       --python tests/clients/blender_addon.py -- ADDON.zip WORKDIR CASE...
#   CASE: LABEL:FILE.sisr:CLIP:FIRST:COUNT:DECODED.bvh   (CLIP "" = the first, "#K" = the
#   Clip menu's K-th item, else the clip's path; COUNT 0 = all)
#
# Installs the add-on from its zip as a user would (Preferences > Add-ons > Install, into
# BLENDER_USER_SCRIPTS), enables it, then for each case imports the clip through File > Import >
# SISR (bpy.ops.import_anim.sisr) and DECODED.bvh (unsisrz's output of the same clip and range)
# through Blender's own BVH importer, and compares the two armatures: the same bones, parents,
# rotation mode, frame range and scene rate, and the world position of every bone's head and
# tail in every frame within 1e-4.  Last, File > Export > SISR of the first imported armature
# at a bound of 0.01 degrees: the file must open (sisr package) with the armature's frames and
# bones, and its channels must be within the bound of Blender's own BVH export of the same
# armature; and lossless: the file restores that BVH export byte for byte.  Prints one "ADDON label status=PASS|FAIL ..." line per check; exit 1 on any FAIL.
import builtins
import os
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
ZIP, WORK, CASES = argv[0], argv[1], argv[2:]
failed = False


def say(label, ok, detail=""):
    global failed
    failed |= not ok
    print(f"ADDON {label} status={'PASS' if ok else 'FAIL'} {detail}", flush=True)


bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
bpy.ops.preferences.addon_enable(module="sisr_io")
import sisr_io  # noqa: E402  (installed just above)

say("install", hasattr(bpy.ops.import_anim, "sisr") and hasattr(bpy.ops.export_anim, "sisr"),
    f"from {os.path.basename(ZIP)} into {os.environ.get('BLENDER_USER_SCRIPTS', '?')}")

from io_anim_bvh import import_bvh  # noqa: E402

import_bvh.open = lambda f, m="r", *a, **k: builtins.open(f, m.replace("U", ""), *a, **k)


def new_objects(before):
    return [o for o in bpy.data.objects if o.name not in before]


def import_with(op, **kw):
    before = {o.name for o in bpy.data.objects}
    rc = op(**kw)
    objs = [o for o in new_objects(before) if o.type == "ARMATURE"]
    return rc, (objs[0] if objs else None)


def positions(arm, frames):
    out = []
    for f in frames:
        bpy.context.scene.frame_set(f)
        for b in arm.pose.bones:
            out.append((arm.matrix_world @ b.head, arm.matrix_world @ b.tail))
    return out


first_arm = None
for case in CASES:
    label, path, clip, first, count, decoded = case.split(":")
    first, count = int(first), int(count)
    kw = dict(filepath=path, first_frame=first, frame_count=count, rotate_mode="NATIVE",
              update_scene_fps=True, update_scene_duration=True)
    if clip.startswith("#"):
        kw["clip"] = clip[1:]  # the Clip menu's item: the clip's index
    elif clip:
        kw["clip_name"] = clip
    rc1, a1 = import_with(bpy.ops.import_anim.sisr, **kw)
    fps1 = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    rc2, a2 = import_with(bpy.ops.import_anim.bvh, filepath=decoded, rotate_mode="NATIVE",
                          update_scene_fps=True, update_scene_duration=True)
    fps2 = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    if a1 is None or a2 is None:
        say(label, False, f"import: sisr {rc1} {a1}, bvh {rc2} {a2}")
        continue
    first_arm = first_arm or a1
    act1, act2 = a1.animation_data.action, a2.animation_data.action
    r1, r2 = tuple(act1.frame_range), tuple(act2.frame_range)
    same = ([b.name for b in a1.data.bones] == [b.name for b in a2.data.bones]
            and [b.parent.name if b.parent else "" for b in a1.data.bones]
            == [b.parent.name if b.parent else "" for b in a2.data.bones]
            and [b.rotation_mode for b in a1.pose.bones] == [b.rotation_mode for b in a2.pose.bones]
            and r1 == r2 and abs(fps1 - fps2) < 1e-9)
    if not same:
        say(label, False, f"armature or action differ: ranges {r1} {r2}, fps {fps1} {fps2}, "
            f"bones {len(a1.data.bones)} {len(a2.data.bones)}")
        continue
    frames = list(range(int(r1[0]), int(r1[1]) + 1))
    p1, p2 = positions(a1, frames), positions(a2, frames)
    dev = max(max((h1 - h2).length, (t1 - t2).length) for (h1, t1), (h2, t2) in zip(p1, p2))
    say(label, dev <= 1e-4, f"frames={len(frames)} bones={len(a1.data.bones)} max_dev={dev:.3g} "
        f"fps={fps1:g} action={act1.name}")

if first_arm is not None:
    import numpy as np
    sisrlib = sisr_io.sisrlib
    bpy.ops.object.select_all(action="DESELECT")
    first_arm.select_set(True)
    bpy.context.view_layer.objects.active = first_arm
    act = first_arm.animation_data.action
    fs, fe = int(act.frame_range[0]), int(act.frame_range[1])
    out = os.path.join(WORK, "export.sisr")
    rc = bpy.ops.export_anim.sisr(filepath=out, bound="ANGLE", max_error=0.01,
                                  frame_start=fs, frame_end=fe)
    ref = os.path.join(WORK, "export.bvh")
    bpy.ops.export_anim.bvh(filepath=ref, frame_start=fs, frame_end=fe)
    ok, detail = rc == {"FINISHED"} and os.path.exists(out), f"rc={rc}"
    if ok:
        with sisrlib.open(out) as a:
            c = a[0]
            got = c.channels().astype(np.float64)
            names = c.skeleton.names
            rot = np.array(["rotation" in n for n in c.skeleton.channel_names])
        text = open(ref).read().split("Frame Time:")[1].split("\n", 1)[1]
        want = np.array(text.split(), dtype=np.float64).reshape(got.shape)
        err = np.abs(got - want)[:, rot].max()
        ok = (got.shape[0] == fe - fs + 1 and names == [b.name for b in first_arm.data.bones]
              and err <= 0.01 + 1e-6)
        detail = f"frames={got.shape[0]} joints={len(names)} max_rot_err={err:.3g}"
    say("export", ok, detail)

    # lossless: the .sisr holds Blender's BVH export byte for byte
    out2 = os.path.join(WORK, "export-lossless.sisr")
    rc = bpy.ops.export_anim.sisr(filepath=out2, bound="LOSSLESS", frame_start=fs, frame_end=fe)
    ok, detail = rc == {"FINISHED"} and os.path.exists(out2), f"rc={rc}"
    if ok:
        back = os.path.join(WORK, "export-lossless.bvh")
        sisrlib.decompress(out2, back)
        ok = open(back, "rb").read() == open(ref, "rb").read()
        detail = f"{os.path.getsize(ref)} bytes of BVH in {os.path.getsize(out2)}, restored byte for byte: {ok}"
    say("export-lossless", ok, detail)

sys.exit(1 if failed else 0)
