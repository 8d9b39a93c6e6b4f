"""blender_import.py -- build an mcpm scene in Blender and render it with Cycles.

    blender -b --factory-startup --python tools/ports/blender_import.py -- \\
        SCENE OUT.pfm SPP [--size WxH] [--seed N] [--threads N]
        [--max-bounces N] [--spheres mesh|points] [--sphere-segments N]
        [--split-lights R] [--emission twosided] [--shading-normals on|off]
        [--filter box|gaussian|blackman_harris] [--save FILE.blend] [--no-render]

--split-lights R cuts every emitting triangle until Cycles samples it by
area for every receiver farther from its plane than R times the scene's
size, the diagonal of its geometry's bounding box (docs/verification.md:
Cycles 3.4's solid-angle sampling of triangle lights reads dark at grazing
angles); the geometry is unchanged.  R is relative, so a scene in
millimetres is cut as finely, for its size, as one in metres (1e-4 cuts the
lamp of a 5.55-unit Cornell box as an absolute 0.001 did).  --emission twosided and --filter (width 1.5 for the latter two: Cycles'
defaults) undo a convention, to measure what it changes on the calibration
scene; --max-bounces 0 renders direct light only (mcpm: --pt-paths 'EL|EDL').

It reads the scene with tools/ports/mcpm_scene.py, mcpm's own rules and messages
in plain Python (a scene mcpm refuses is refused here, exit 2, before
Blender is needed), and builds the same scene in Blender:
one mesh object per material, the spheres, the point lights, the camera and
a black world.  Then it renders with Cycles -- no clamping, caustics on,
denoising and adaptive sampling off, a one-pixel box filter, linear float
output -- and writes OUT.pfm (mcpm's PFM layout: little-endian, bottom row
first).  Without --no-render a Blender user can also just keep the .blend
(--save) and open the scene in Blender.

Every convention below is the one mcpm uses, and each radiometric one is
calibrated by tests/crosscheck/calib.scene against a closed form
(docs/verification.md, "Verify your renderer against mcpm"):
  - emission: mcpm's radiance Le is Cycles' Emission colour Le at strength 1;
  - sidedness: a triangle emits from its front face (counter-clockwise
    winding, Blender's face normal) unless its material is `twosided`; a
    sphere emits outward.  Cycles' Emission emits from both faces, so the
    back face gets a black shader through Geometry > Backfacing;
  - BSDFs: diffuse = Diffuse BSDF (roughness 0); mirror = Glossy BSDF,
    Sharp, colour = reflectance (no Fresnel); glass = Glass BSDF, Sharp, the
    scene's IOR, the front face outside -- with a tint, a Fresnel-weighted mix
    of an untinted sharp Glossy and a tinted sharp Refraction, because
    mcpm tints the transmission only (src/bsdf.c) and Glass BSDF tints both;
  - shading normals: a triangle mcpm shades smooth (OBJ `vn` on its three
    corners, none zero) is a smooth face whose custom split normals are
    those `vn`, made unit, so that Cycles interpolates the same normals,
    and the object's shadow terminator offsets are 0 (mcpm has none);
    --shading-normals off makes every face flat, as mcpm's option does.
    Where the shading and geometric normals disagree on a direction's
    side (near a silhouette) Cycles keeps its own rules, not necessarily
    mcpm's (docs/algorithm.md, "Shading normals"), and it applies no
    adjoint correction -- which only photons need, not a path tracer's
    camera paths;
  - spheres: a smooth-shaded UV sphere of 256 x 128 segments (its area is
    1.3e-4 short of the sphere's); --spheres points uses Cycles' analytic
    point-cloud spheres, which do not refract in Cycles 3.4 (a glass sphere
    reads 12 % dark, docs/verification.md);
  - camera: mcpm's FOV is the vertical field of view, whatever the aspect;
  - point lights: intensity I [W/sr] is a Blender point light of radius 0
    and power 4 pi I [W];
  - pixel filter: mcpm counts a sample only in its own pixel (a box of one
    pixel); Cycles' Box filter of width 1 is the same.
Python inside Blender: no package beyond Blender's own bpy; the reader
(tools/ports/mcpm_scene.py, tools/ports/mcpm_lex.py) runs in any python3.
"""
import math
import os
import struct
import sys


def _here():
    """This script's folder, where mcpm_scene.py is: from __file__, or from
    Blender's --python argument if the script runs without one."""
    f = globals().get('__file__')
    for flag in ('--python', '-P'):
        if not f and flag in sys.argv[:-1]:
            f = sys.argv[sys.argv.index(flag) + 1]
    return os.path.dirname(os.path.abspath(f or 'tools/ports/blender_import.py'))


sys.path.insert(0, _here())
from mcpm_lex import SceneError  # noqa: E402 (after the path it is found on)
from mcpm_lex import norm_big  # noqa: E402
from mcpm_scene import print_warnings, read_scene  # noqa: E402


# ---- Blender ------------------------------------------------------------

def node_material(bpy, m, args):
    """The Cycles shader of mcpm material m (conventions: module docstring)."""
    mat = bpy.data.materials.new(m.name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new('ShaderNodeOutputMaterial')
    if m.kind == 'diffuse':
        bsdf = nt.nodes.new('ShaderNodeBsdfDiffuse')
        bsdf.inputs['Roughness'].default_value = 0.0
    elif m.kind == 'mirror':
        bsdf = nt.nodes.new('ShaderNodeBsdfGlossy')
        bsdf.distribution = 'SHARP'
    elif m.color == (1, 1, 1):
        bsdf = nt.nodes.new('ShaderNodeBsdfGlass')
        bsdf.distribution = 'SHARP'
        bsdf.inputs['IOR'].default_value = m.ior
    else:
        bsdf = tinted_glass(nt, m)
    if m.kind != 'glass' or m.color == (1, 1, 1):
        bsdf.inputs['Color'].default_value = tuple(m.color) + (1.0,)
    shader = bsdf.outputs[0]
    if any(x > 0 for x in m.emission):
        shader = add_emission(nt, m, shader, args)
    nt.links.new(shader, out.inputs['Surface'])
    return mat


def tinted_glass(nt, m):
    """Fresnel-weighted untinted reflection + tinted refraction: mcpm's glass
    with a tint (src/bsdf.c tints the transmission only)."""
    fres = nt.nodes.new('ShaderNodeFresnel')
    fres.inputs['IOR'].default_value = m.ior
    refl = nt.nodes.new('ShaderNodeBsdfGlossy')
    refl.distribution = 'SHARP'
    refl.inputs['Color'].default_value = (1, 1, 1, 1)
    refr = nt.nodes.new('ShaderNodeBsdfRefraction')
    refr.distribution = 'SHARP'
    refr.inputs['IOR'].default_value = m.ior
    refr.inputs['Color'].default_value = tuple(m.color) + (1.0,)
    mix = nt.nodes.new('ShaderNodeMixShader')
    nt.links.new(fres.outputs['Fac'], mix.inputs['Fac'])
    nt.links.new(refr.outputs[0], mix.inputs[1])
    nt.links.new(refl.outputs[0], mix.inputs[2])
    return mix


def add_emission(nt, m, shader, args):
    """Emission of radiance Le (strength 1), from the front face only unless
    the material is twosided (or --emission twosided asks for Cycles'
    default, to measure what it changes)."""
    em = nt.nodes.new('ShaderNodeEmission')
    em.inputs['Color'].default_value = tuple(m.emission) + (1.0,)
    em.inputs['Strength'].default_value = 1.0
    emit = em.outputs[0]
    if not (m.twosided or args.emission == 'twosided'):
        geo = nt.nodes.new('ShaderNodeNewGeometry')
        black = nt.nodes.new('ShaderNodeEmission')
        black.inputs['Strength'].default_value = 0.0
        mix = nt.nodes.new('ShaderNodeMixShader')
        nt.links.new(geo.outputs['Backfacing'], mix.inputs['Fac'])
        nt.links.new(em.outputs[0], mix.inputs[1])
        nt.links.new(black.outputs[0], mix.inputs[2])
        emit = mix.outputs[0]
    if m.kind == 'diffuse' and m.color == (0, 0, 0):
        return emit  # mcpm's `emissive`: a black surface that emits
    add = nt.nodes.new('ShaderNodeAddShader')
    nt.links.new(shader, add.inputs[0])
    nt.links.new(emit, add.inputs[1])
    return add.outputs[0]


def _cross(a, b, c):
    """(b - a) x (c - a)."""
    e1, e2 = [b[k] - a[k] for k in range(3)], [c[k] - a[k] for k in range(3)]
    return (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0])


def split_pieces(t, reach):
    """Cut triangle t into n^2 congruent ones so that |N| x longest edge
    (|N| = twice the area) is at most `reach`: Cycles 3.4 samples a
    triangle light by solid angle for receivers nearer its plane than that,
    and that sampler reads dark at grazing angles (docs/verification.md);
    by area it is exact; the geometry is unchanged.  Each piece as the barycentrics (of t[1], t[2])
    of its corners."""
    twice_area = math.sqrt(sum(x * x for x in _cross(*t)))
    longest = math.sqrt(max(sum((t[a][k] - t[b][k]) ** 2 for k in range(3))
                            for a, b in ((0, 1), (0, 2), (1, 2))))
    n = max(1, int(math.ceil((twice_area * longest / reach) ** (1.0 / 3))))
    out = []
    for i in range(n):
        for j in range(n - i):
            out.append(((i / n, j / n), ((i + 1) / n, j / n), (i / n, (j + 1) / n)))
            if i + j < n - 1:
                out.append((((i + 1) / n, j / n), ((i + 1) / n, (j + 1) / n),
                            (i / n, (j + 1) / n)))
    return out


def _lerp(t, b):
    """The point (or vector) of barycentrics b = (u, v) on t: t[0] + u
    (t[1] - t[0]) + v (t[2] - t[0]), as the pieces' corners are cut."""
    return tuple(t[0][k] + b[0] * (t[1][k] - t[0][k]) + b[1] * (t[2][k] - t[0][k])
                 for k in range(3))


def scene_size(sc):
    """The diagonal of the bounding box of the triangles and spheres."""
    pts = [p for t in sc.tris.values() for tri in t for p in tri]
    for c, r, _ in sc.spheres:
        pts += [tuple(x - r for x in c), tuple(x + r for x in c)]
    return math.sqrt(sum((max(p[k] for p in pts) - min(p[k] for p in pts)) ** 2
                         for k in range(3)))


def split_mesh(sc, name, reach):
    """Material `name`'s triangles, their corner normals (per triangle 3
    indices into the returned normals, or None: flat) and those normals;
    cut by split_pieces if it emits and reach > 0.  A cut smooth triangle's
    new corners get its normals interpolated there and made unit, as Blender
    keeps them: within a piece Cycles then interpolates between those, a
    field that differs from mcpm's (interpolated over the whole triangle,
    then made unit) by the curvature of normalisation across one piece."""
    tris, vn, normals = sc.tris.get(name, []), sc.tri_vn.get(name, []), list(sc.normals)
    if not (reach > 0 and any(x > 0 for x in sc.materials[name].emission)):
        return tris, vn, normals
    out_t, out_vn = [], []
    for t, v in zip(tris, vn):
        for piece in split_pieces(t, reach):
            out_t.append(tuple(_lerp(t, b) for b in piece))
            if v is not None:
                corners = [norm_big(_lerp([normals[i] for i in v], b)) for b in piece]
                normals.extend(corners)
                out_vn.append(tuple(range(len(normals) - 3, len(normals))))
            else:
                out_vn.append(None)
    return out_t, out_vn, normals


def split_lights(sc, rel):
    """--split-lights: each emitting material's triangles, cut so that
    Cycles samples them by area for receivers farther than rel x
    scene_size(sc) from their plane; the other materials' as they are."""
    reach = rel * scene_size(sc) if rel > 0 else 0.0
    return {n: split_mesh(sc, n, reach)[0] for n in sc.order}


def mesh_data(tris, vn, normals):
    """Blender mesh data of triangles tris: each keeps its own three
    vertices; per face whether it shades smooth (vn[i] is not None); per
    corner (loop) its normal: the scene normals vn[i] names, or a flat
    face's geometric normal, so that the custom split normals Cycles
    interpolates are mcpm's shading normals."""
    verts, faces, smooth, loops = [], [], [], []
    for t, v in zip(tris, vn):
        faces.append((len(verts), len(verts) + 1, len(verts) + 2))
        verts.extend(t)
        smooth.append(v is not None)
        if v is not None:
            loops.extend(normals[i] for i in v)
        else:
            loops.extend([norm_big(_cross(*t))] * 3)
    return verts, faces, smooth, loops


def meshes(sc, args):
    """Per material with triangles its mesh_data, lamps cut by
    --split-lights, every face flat under --shading-normals off (as mcpm's
    option renders it)."""
    reach = args.split_lights * scene_size(sc) if args.split_lights > 0 else 0.0
    out = {}
    for n in sc.order:
        tris, vn, normals = split_mesh(sc, n, reach)
        if args.shading_normals == 'off':
            vn = [None] * len(tris)
        if tris:
            out[n] = mesh_data(tris, vn, normals)
    return out


def build_mesh(bpy, name, data, mat):
    """One object per material, from its mesh_data:
    smooth faces carry the scene's corner normals as custom split normals
    (which need auto smooth in Blender 3.x), flat ones their own."""
    verts, faces, smooth, loops = data
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    for p, sm in zip(me.polygons, smooth):
        p.use_smooth = sm
    if any(smooth):
        me.use_auto_smooth = True
        me.auto_smooth_angle = math.pi
        me.normals_split_custom_set(loops)
    me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    # Cycles' default (0.1) starts shadow rays from smooth faces off the
    # triangle, towards the surface the normals suggest; mcpm traces the
    # triangles as they are
    ob.cycles.shadow_terminator_geometry_offset = 0.0
    ob.cycles.shadow_terminator_offset = 0.0
    bpy.context.scene.collection.objects.link(ob)


def build_sphere_points(bpy, i, centre, radius, mat):
    """An analytic sphere: a one-point point cloud (Cycles renders points as
    true spheres), made by Geometry Nodes' Mesh to Points."""
    me = bpy.data.meshes.new('sphere%d' % i)
    me.from_pydata([centre], [], [])
    ob = bpy.data.objects.new('sphere%d' % i, me)
    bpy.context.scene.collection.objects.link(ob)
    mod = ob.modifiers.new('points', 'NODES')
    ng = bpy.data.node_groups.new('sphere%d' % i, 'GeometryNodeTree')
    ng.inputs.new('NodeSocketGeometry', 'Geometry')
    ng.outputs.new('NodeSocketGeometry', 'Geometry')
    gin = ng.nodes.new('NodeGroupInput')
    gout = ng.nodes.new('NodeGroupOutput')
    m2p = ng.nodes.new('GeometryNodeMeshToPoints')
    m2p.inputs['Radius'].default_value = radius
    setm = ng.nodes.new('GeometryNodeSetMaterial')
    setm.inputs['Material'].default_value = mat
    ng.links.new(gin.outputs[0], m2p.inputs['Mesh'])
    ng.links.new(m2p.outputs['Points'], setm.inputs['Geometry'])
    ng.links.new(setm.outputs['Geometry'], gout.inputs[0])
    mod.node_group = ng


def build_sphere_mesh(bpy, i, centre, radius, mat, seg=256):
    """A tessellated sphere (--spheres mesh), smooth-shaded: seg x seg/2
    quads, their area 1.3e-4 short of the sphere's for 256, 2e-3 for 64."""
    import bmesh
    me = bpy.data.meshes.new('sphere%d' % i)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=seg, v_segments=seg // 2, radius=radius)
    bm.to_mesh(me)
    bm.free()
    for p in me.polygons:
        p.use_smooth = True
    me.materials.append(mat)
    ob = bpy.data.objects.new('sphere%d' % i, me)
    ob.location = centre
    bpy.context.scene.collection.objects.link(ob)


def build_camera(bpy, sc):
    """mcpm's pinhole: fwd = look - eye, right = fwd x up, up' = right x fwd;
    Blender's camera looks down its -Z with +Y up; the FOV is vertical."""
    from mathutils import Matrix, Vector
    eye, look, up, fov = sc.camera
    fwd = (Vector(look) - Vector(eye)).normalized()
    right = fwd.cross(Vector(up)).normalized()
    upp = right.cross(fwd)
    cam = bpy.data.cameras.new('camera')
    cam.sensor_fit = 'VERTICAL'
    cam.sensor_height = 24.0
    cam.lens = cam.sensor_height / (2 * math.tan(math.radians(fov) / 2))
    cam.clip_start, cam.clip_end = 1e-6, 1e12
    ob = bpy.data.objects.new('camera', cam)
    m = Matrix.Identity(4)
    for r in range(3):
        m[r][0], m[r][1], m[r][2], m[r][3] = right[r], upp[r], -fwd[r], eye[r]
    ob.matrix_world = m
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.scene.camera = ob


def build_point_light(bpy, i, pos, intensity):
    """Intensity I [W/sr] -> power 4 pi I [W], radius 0 (calibrated)."""
    mx = max(intensity)
    li = bpy.data.lights.new('point%d' % i, 'POINT')
    li.energy = 4 * math.pi * mx
    li.color = tuple(x / mx for x in intensity) if mx > 0 else (0, 0, 0)
    li.shadow_soft_size = 0.0
    ob = bpy.data.objects.new('point%d' % i, li)
    ob.location = pos
    bpy.context.scene.collection.objects.link(ob)


def setup_render(bpy, sc, args):
    """Cycles as an unbiased reference: no clamping, caustics on, no
    denoising, no adaptive sampling, no light threshold, a 1-pixel box
    filter, a black world, linear float output."""
    s = bpy.context.scene
    s.render.engine = 'CYCLES'
    w, h = args.size or sc.size
    s.render.resolution_x, s.render.resolution_y = w, h
    s.render.resolution_percentage = 100
    s.render.pixel_aspect_x = s.render.pixel_aspect_y = 1
    c = s.cycles
    c.device = 'CPU'
    c.samples = args.spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.seed = args.seed
    c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
    c.caustics_reflective = c.caustics_refractive = True
    c.blur_glossy = 0.0
    c.light_sampling_threshold = 0.0
    c.pixel_filter_type = args.filter.upper()
    c.filter_width = 1.0 if args.filter == 'box' else 1.5
    c.film_exposure = 1.0
    b = args.max_bounces
    c.max_bounces = c.diffuse_bounces = c.glossy_bounces = b
    c.transmission_bounces = c.transparent_max_bounces = b
    c.volume_bounces = 0
    c.min_light_bounces = 0
    c.sample_offset = 0
    s.render.threads_mode = 'FIXED'
    s.render.threads = args.threads
    s.view_settings.view_transform = 'Standard'
    s.view_settings.look = 'None'
    s.view_settings.exposure = 0.0
    s.view_settings.gamma = 1.0
    world = bpy.data.worlds.new('black')
    world.use_nodes = True
    world.node_tree.nodes['Background'].inputs['Color'].default_value = (0, 0, 0, 1)
    world.node_tree.nodes['Background'].inputs['Strength'].default_value = 0.0
    s.world = world


def build(bpy, sc, args):
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    mats = {n: node_material(bpy, sc.materials[n], args) for n in sc.order}
    for n, mesh in meshes(sc, args).items():
        build_mesh(bpy, n, mesh, mats[n])
    for i, (c, r, n) in enumerate(sc.spheres):
        if args.spheres == 'points':
            build_sphere_points(bpy, i, c, r, mats[n])
        else:
            build_sphere_mesh(bpy, i, c, r, mats[n], args.sphere_segments)
    for i, (p, inten) in enumerate(sc.points):
        build_point_light(bpy, i, p, inten)
    build_camera(bpy, sc)
    setup_render(bpy, sc, args)


def write_pfm(path, w, h, rgba):
    """mcpm's PFM: 'PF', scale -1 (little-endian), bottom row first -- the
    order Blender keeps its pixels in."""
    rgb = [rgba[i] for i in range(len(rgba)) if i % 4 != 3]
    tmp = path + '.tmp'
    with open(tmp, 'wb') as f:
        f.write(b'PF\n%d %d\n-1\n' % (w, h))
        f.write(struct.pack('<%df' % len(rgb), *rgb))
    os.replace(tmp, path)


def render(bpy, out):
    """Render to a float EXR beside OUT (linear: no view transform touches
    a float file), read it back, write the PFM."""
    s = bpy.context.scene
    exr = out + '.exr'
    s.render.image_settings.file_format = 'OPEN_EXR'
    s.render.image_settings.color_depth = '32'
    s.render.image_settings.exr_codec = 'NONE'
    s.render.filepath = exr
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(exr)
    w, h = img.size
    write_pfm(out, w, h, list(img.pixels[:]))
    bpy.data.images.remove(img)
    os.remove(exr)


def parse_args(argv):
    import argparse
    p = argparse.ArgumentParser(prog='blender_import.py')
    p.add_argument('scene')
    p.add_argument('out')
    p.add_argument('spp', type=int)
    p.add_argument('--size', type=lambda s: tuple(int(x) for x in s.split('x')))
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--threads', type=int, default=2)
    p.add_argument('--max-bounces', type=int, default=1024)
    p.add_argument('--spheres', choices=('points', 'mesh'), default='mesh')
    p.add_argument('--sphere-segments', type=int, default=256, metavar='N')
    p.add_argument('--split-lights', type=float, default=0.0, metavar='R')
    p.add_argument('--emission', choices=('mcpm', 'twosided'), default='mcpm')
    p.add_argument('--shading-normals', choices=('on', 'off'), default='on')
    p.add_argument('--filter', choices=('box', 'gaussian', 'blackman_harris'), default='box')
    p.add_argument('--save')
    p.add_argument('--no-render', action='store_true')
    return p.parse_args(argv)


def main():
    """The scene is read (and refused) before Blender is needed, so a bad
    scene gets mcpm's message under plain python3 too."""
    argv = sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else sys.argv[1:]
    args = parse_args(argv)
    try:
        sc = read_scene(args.scene)
    except SceneError as e:
        sys.stderr.buffer.write(('blender_import: %s\n' % e).encode('utf-8', 'surrogateescape'))
        sys.exit(2)
    print_warnings(sc)
    try:
        import bpy
    except ImportError:
        sys.stderr.write("blender_import: needs Blender's Python module bpy: run it as blender -b "
                         "--python tools/ports/blender_import.py -- ARGS (python3 tools/ports/mcpm_scene.py "
                         "SCENE reads a scene without Blender)\n")
        sys.exit(2)
    build(bpy, sc, args)
    if args.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save))
    if not args.no_render:
        render(bpy, args.out)


if __name__ == '__main__':
    main()
