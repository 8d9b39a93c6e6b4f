"""mcpm_scene.py -- mcpm's scene, OBJ and MTL reader in plain Python 3.

    python3 tools/ports/mcpm_scene.py [--materials] SCENE...

reads each scene as mcpm does and prints one line per scene: `SCENE: ok
(T triangles, S spheres, P point lights, M materials)`, or the error
mcpm would give, `SCENE: error: FILE:LINE: MESSAGE`; warnings go to
stderr.  Exit 0 if every scene was read, 2 if one was refused.  With
--materials it prints instead, for each material, `SCENE: material NAME
KIND ...`, the scene line it became, as `mcpm --materials` does (a scene
nothing lights is then read too).
tools/ports/blender_import.py builds Blender scenes from what read_scene()
returns; tests/tools/test_blender_import.c feeds this reader tests/bad/.

The rules and the messages are those of the C reader, which stays the
reference (src/lex.c, src/parse.c, src/obj.c, src/mtl.c, src/scene.c,
src/io.c; grammar, limits and the MTL mapping in docs/scene-format.md):
  - files: only regular files are read, refused from stat() before they
    are opened (a FIFO never blocks, a device is never read), opened
    non-blocking, at most 1 GiB (IO_READ_MAX) read, whatever the file
    claims; UTF-16, NUL bytes and lone-CR line endings are refused;
  - lines: split at LF (CRLF tolerated), at most 4096 bytes, tokens split
    at space, tab, CR, VT and FF only, `#` comments anywhere;
  - numbers: decimal only (no nan, inf, hex), finite, magnitude <= 1e15,
    then rounded to float as mcpm's default build stores them; integers
    exact, within 32 bits;
  - faces: at least 3 indices, each i, i/t, i//n or i/t/n, 1-based or
    negative, every one checked before a triangle is added; zero-area
    triangles (an exactly zero cross product) dropped;
  - OBJ `vn`: made unit (v3_norm_big) into Scene.normals; each triangle's
    corner normals in Scene.tri_vn, None (flat) if a corner has no normal
    or a zero one;
  - every range check of parse.c and obj.c, in the same order, and the
    scene's own limits (coordinates within 1e12, spheres not too small for
    float precision, extent at least 1e-9);
  - messages quote user text with control bytes as \\xNN and the UTF-8
    byte-order mark as \\ufeff (src/err.c err_escape).
The checks compute in double on the float-rounded values, where mcpm
computes in float: a value within rounding of a limit may be judged
differently.  One warning differs: faces are reported as repeats only when
they repeat an earlier face exactly (same positions, same winding), where
mcpm (src/overlap.c) also finds reversed and coplanar overlapping faces.  Python 3 only, no package beyond the standard library.
"""
import math
import os
import sys

from mcpm_lex import (F32, MAX_DEPTH, MAX_RES, NAME_MAX, SPHERE_MIN_REL, EXTENT_MIN, STRTOD, Lex,
                      Material, Scene, SceneError, add_face, add_material, check_coord,
                      default_material, join, norm_big, read_text,
                      warn_repeated_faces)


# ---- scene files (src/parse.c) -----------------------------------------------

class File:
    """One file being read: its lexer, its own vertices, its material."""

    def __init__(self, sc, lx, stack):
        self.sc, self.lx, self.stack, self.verts, self.mat = sc, lx, stack, [], None

    def want(self, lo, hi, unit):
        n = len(self.lx.tok) - 1
        if not lo <= n <= hi:
            self.lx.fail("'%s' takes %d %s, got %d" % (self.lx.tok[0], lo, unit, n) if lo == hi
                         else "'%s' takes %d or %d %s, got %d" % (self.lx.tok[0], lo, hi, unit, n))

    def colour(self, first, unit01, what):
        v = self.lx.reals(first, 3)
        for k in range(3):
            if v[k] < 0 or (unit01 and v[k] > 1):
                self.lx.fail(('%s must be in [0,1] (got %s)' if unit01 else
                              '%s must be >= 0 (got %s)') % (what, self.lx.tok[first + k]))
        return tuple(v)

    def need_mat(self):
        if self.mat is None:
            self.lx.fail("no material selected (use 'use NAME')")


def d_size(f):
    f.want(2, 2, 'numbers')
    w, h = f.lx.int(1), f.lx.int(2)
    if f.sc.have_size:
        f.lx.fail('size already defined')
    if w <= 0 or h <= 0:
        f.lx.fail('image size must be positive (got %dx%d)' % (w, h))
    if w > MAX_RES or h > MAX_RES:
        f.lx.fail('image size %dx%d exceeds %d' % (w, h, MAX_RES))
    f.sc.size, f.sc.have_size = (w, h), True


def _norm(a):
    n = sum(x * x for x in a) ** 0.5
    return [x / n for x in a] if n > 0 else list(a)


def d_camera(f):
    f.want(10, 10, 'numbers')
    v = f.lx.reals(1, 10)
    if f.sc.camera is not None:
        f.lx.fail('camera already defined')
    if not 0 < v[9] < 180:
        f.lx.fail('fov must be in (0, 180) (got %s)' % f.lx.tok[10])
    check_coord(f.lx, v[0:3])
    check_coord(f.lx, v[3:6])
    d = [v[3 + k] - v[k] for k in range(3)]
    if sum(x * x for x in d) == 0:
        f.lx.fail('camera eye and look-at coincide')
    a, b = _norm(d), _norm(v[6:9])
    c = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    if sum(x * x for x in c) ** 0.5 < 1e-4:
        f.lx.fail('camera up is parallel to the view direction')
    f.sc.camera = (tuple(v[0:3]), tuple(v[3:6]), tuple(v[6:9]), v[9])


def _plain(tok, first):
    """Tokens from first up to the next material option keyword."""
    k = first
    while k < len(tok) and tok[k] not in ('emit', 'twosided'):
        k += 1
    return k - first


def _mat_kind(f, n, m):
    lx, kind = f.lx, f.lx.tok[2]
    words = [k for k in range(3, 3 + n) if not STRTOD.match(lx.tok[k])]
    if words and words[0] >= 3 + (1 if kind == 'glass' else 3):
        lx.fail("unknown material option '%s'" % lx.tok[words[0]])
    if kind in ('diffuse', 'mirror', 'emissive'):
        if n != 3:
            lx.fail("'%s' takes 3 numbers, got %d" % (kind, n))
        if kind == 'emissive':  # a black Lambertian surface that emits
            m.color, m.emission = (0.0, 0.0, 0.0), f.colour(3, False, 'emission')
        else:
            m.kind = kind
            m.color = f.colour(3, True, 'reflectance' if kind == 'mirror' else 'albedo')
    elif kind == 'glass':
        if n not in (1, 4):
            lx.fail("'%s' takes 1 or 4 numbers, got %d" % (kind, n))
        m.kind, m.color, m.ior = 'glass', (1.0, 1.0, 1.0), lx.real(3)
        if not m.ior >= 1:
            lx.fail('ior must be >= 1 (got %s)' % lx.tok[3])
        if n == 4:
            m.color = f.colour(4, True, 'tint')
    else:
        lx.fail("unknown material kind '%s' (expected diffuse, mirror, glass or emissive)" % kind)


def _mat_options(f, k, have_emit, m):
    tok = f.lx.tok
    while k < len(tok):
        o, n = tok[k], _plain(tok, k + 1)
        if o == 'twosided':
            if m.twosided:
                f.lx.fail("'twosided' given twice")
            if n > 0:
                f.lx.fail("unknown material option '%s'" % tok[k + 1])
            m.twosided = True
        else:
            if have_emit:
                f.lx.fail("'emit' given twice")
            if n != 3:
                f.lx.fail("'emit' takes 3 numbers, got %d" % n)
            m.emission, have_emit = f.colour(k + 1, False, 'emission'), True
        k += 1 + n


def d_material(f):
    tok = f.lx.tok
    if len(tok) < 3:
        f.lx.fail("'material' needs a name and a kind")
    if len(tok[1].encode('utf-8', 'surrogateescape')) >= NAME_MAX:
        f.lx.fail("material name '%s' too long (max %d characters)" % (tok[1], NAME_MAX - 1))
    m = Material(tok[1], 'diffuse', (0.0, 0.0, 0.0), emission=(0.0, 0.0, 0.0))
    n = _plain(tok, 3)
    _mat_kind(f, n, m)
    _mat_options(f, 3 + n, tok[2] == 'emissive', m)
    add_material(f.sc, m, f.lx.file, f.lx.line)


def d_use(f):
    f.want(1, 1, 'name')
    if f.lx.tok[1] not in f.sc.materials:
        f.lx.fail("unknown material '%s'" % f.lx.tok[1])
    f.mat = f.lx.tok[1]


def d_vertex(f):
    f.want(3, 4, 'numbers')
    v = f.lx.reals(1, len(f.lx.tok) - 1)  # w is checked, then ignored
    check_coord(f.lx, v[0:3])
    f.verts.append(tuple(v[0:3]))


def d_face(f):
    f.need_mat()
    add_face(f.lx, f.verts, f.sc, f.mat)


def d_sphere(f):
    f.want(4, 4, 'numbers')
    v = f.lx.reals(1, 4)
    if not v[3] > 0:
        f.lx.fail('sphere radius must be > 0 (got %s)' % f.lx.tok[4])
    f.need_mat()
    check_coord(f.lx, v[0:3])
    check_coord(f.lx, v[3:4])
    c = max(abs(x) for x in v[0:3])
    if not v[3] >= SPHERE_MIN_REL * c:
        f.lx.fail('sphere of radius %g at distance %g from the origin is too small for float '
                  'precision (radius must be >= %g here): move the scene nearer the origin or '
                  'build with make REAL=double' % (v[3], c, SPHERE_MIN_REL * c))
    f.sc.spheres.append((tuple(v[0:3]), v[3], f.mat))


def d_pointlight(f):
    f.want(6, 6, 'numbers')
    p = f.lx.reals(1, 3)
    i = f.colour(4, False, 'intensity')
    check_coord(f.lx, p)
    f.sc.points.append((tuple(p), i))


def _identity(path):
    try:
        st = os.stat(path)
        return (st.st_dev, st.st_ino)
    except OSError:
        return None


def d_include(f):
    f.want(1, 1, 'file name')
    name = f.lx.tok[1]
    is_obj = name.lower().endswith('.obj')
    if not is_obj and not name.lower().endswith('.scene'):
        f.lx.fail("cannot include '%s' (expected a .obj or .scene file)" % name)
    path = join(f.lx.file, name)
    if not is_obj:
        ident = _identity(path)
        for k, (p, i) in enumerate(f.stack):
            if (i == ident) if (i and ident) else (p == path):
                f.lx.fail('include cycle: ' + ' -> '.join([q for q, _ in f.stack[k:]] + [path]))
        if len(f.stack) >= MAX_DEPTH:
            f.lx.fail('includes nested deeper than %d' % MAX_DEPTH)
    text = read_text(path, f.lx.file, f.lx.line)
    (parse_obj if is_obj else parse_text)(f.sc, text, path, f.stack)


DIRECTIVES = {'size': d_size, 'camera': d_camera, 'material': d_material, 'use': d_use,
              'v': d_vertex, 'f': d_face, 'sphere': d_sphere, 'pointlight': d_pointlight,
              'include': d_include}


def parse_text(sc, data, name, stack):
    """One scene file's text, on the include stack meanwhile."""
    f = File(sc, Lex(data, name), stack + [(name, _identity(name))])
    for tok in f.lx.lines():
        run = DIRECTIVES.get(tok[0])
        if run is None:
            f.lx.fail("unknown directive '%s'" % tok[0])
        run(f)


# ---- OBJ and MTL (src/obj.c, src/mtl.c) -----------------------------------

MTL_IGNORED = ('Ns', 'sharpness', 'Pr', 'Pm', 'Ps', 'Pc', 'Pcr', 'aniso', 'anisor', 'norm')
OBJ_IGNORED = ('vp', 'l', 'p', 'o', 'g', 's', 'mg', 'bevel', 'c_interp', 'd_interp', 'lod',
               'usemap', 'maplib', 'shadow_obj', 'trace_obj')
# src/mtl.c mtl_lost: what a mapping drops of what the author asked for
MTL_LOST = ('Kd dropped', 'no Fresnel term', 'the Ks highlight taken as a perfect mirror',
            'the Ks reflection, weaker than Kd, dropped', 'the glossy Ks/Ns highlight dropped',
            'the transparency (d, Tr) dropped')
MTL_WHAT = {'diffuse': 'a diffuse surface of albedo Kd', 'mirror': 'a mirror of reflectance Ks',
            'glass': 'glass'}
WARN_MAX = 16  # src/err.h ERR_WARN_MAX


def _c01(c):
    return tuple(min(1.0, max(0.0, x)) for x in c)


def _mtl_material(d):
    """src/mtl.c mtl_convert, first match: glass-by-illum (4, 6, 7, 9),
    mirror-by-illum (3, 5, 8) with Ks dominant, glass-by-dissolve (d wins
    over Tr), mirror-by-Ks-only, diffuse; glass carries sqrt(Tf) at each of
    a crossing's two refractions.  Returns (material, bits of MTL_LOST)."""
    kd, ks, illum = _c01(d['kd']), _c01(d['ks']), d['illum']
    see = d['d'] < 1 if d['have_d'] else d['tr'] > 0
    kd0, ks0, refl = not any(kd), not any(ks), illum in (3, 5, 8)
    m = Material(d['name'], 'diffuse', emission=d['ke'])
    m.replaceable = True
    lost = 32 if refl and see else 0
    if illum in (4, 6, 7, 9) or (not refl and see):
        m.kind, m.color = 'glass', tuple(F32(math.sqrt(x)) for x in _c01(d['tf']))
        m.ior = d['ni'] if d['ni'] >= 1 else 1.5
        lost |= 0 if kd0 else 1
    elif refl and F32(F32(ks[0] + ks[1]) + ks[2]) > F32(F32(kd[0] + kd[1]) + kd[2]):
        m.kind, m.color = 'mirror', ks
        lost |= (0 if kd0 else 1) | (2 if illum == 5 else 0)
    elif not refl and not ks0 and kd0:
        m.kind, m.color = 'mirror', ks
        lost |= 4
    else:
        m.color = kd
        lost |= 0 if ks0 else 8 if refl else 16 if illum not in (0, 1) else 0
    return m, lost


def _own_kind(sc, what, i):
    """src/mtl.c mtl_own_kind: a material's own warning kind, shared once
    such kinds hold half the records."""
    own = sum(1 for k in sc.warnings if '#' in k)
    return '%s #%d' % (what, i) if own < WARN_MAX // 2 - 1 else '%s #more' % what


def _mtl_notes(sc, d, m, lost, file):
    """src/mtl.c mtl_notes: what the mapping changed, and a Ka lamp."""
    i = sc.order.index(m.name)
    il = 'illum %d' % d['illum'] if d['illum'] >= 0 else 'no illum'
    if lost:
        sc.warn(_own_kind(sc, 'map', i), file, d['line'], "material '%s' (%s) mapped to %s: %s"
                % (m.name, il, MTL_WHAT[m.kind], '; '.join(t for k, t in enumerate(MTL_LOST)
                                                           if lost >> k & 1)))
    ka = d['ka']
    if d['ka_line'] and not any(d['ke']) and max(ka) > 1:
        sc.warn(_own_kind(sc, 'Ka', i), file, d['ka_line'],
                "material '%s' has Ka %g %g %g and no Ke: Ka is ambient reflectance, not "
                "emission, so it emits nothing; for a lamp add Ke, or redefine it in the scene "
                "(material %s emissive R G B)" % (m.name, ka[0], ka[1], ka[2], m.name))


def _mtl_finish(sc, d, file):
    """src/mtl.c mtl_finish: add, accept an identical twin, or yield to the
    scene's own definition."""
    if d is None:
        return
    (m, lost), old = _mtl_material(d), sc.materials.get(d['name'])
    if old is not None and not old.replaceable:
        sc.warn('override', file, d['line'], "material '%s' is defined by the scene: this "
                "definition is not used" % m.name)
    elif old is not None:
        if not old.same(m):
            raise SceneError(file, d['line'], "material '%s' already defined" % m.name)
    else:
        sc.materials[m.name] = m
        sc.order.append(m.name)
        _mtl_notes(sc, d, m, lost, file)


def _mtl_colour(lx):
    n = len(lx.tok) - 1
    if n not in (1, 3):
        lx.fail("'%s' takes 1 or 3 numbers, got %d" % (lx.tok[0], n))
    v = lx.reals(1, n)
    return tuple(v * 3) if n == 1 else tuple(v)


def _mtl_unmodelled(lx, sc):
    """Valid MTL that mcpm does not model: checked, then skipped with a
    warning (True), or not such a statement (False)."""
    tok, k = lx.tok, lx.tok[0]
    form = tok[1] if len(tok) > 1 else ''
    n = len(tok) - 2
    if k in ('Ka', 'Kd', 'Ks', 'Ke', 'Tf') and form in ('xyz', 'spectral'):
        kind = '%s %s' % (k, form)
        if form == 'xyz':
            if n not in (1, 3):
                lx.fail("'%s' takes 1 or 3 numbers, got %d" % (kind, n))
            lx.reals(2, n)
            sc.warn(kind, lx.file, lx.line, "'%s' (a CIE XYZ colour) is not supported: statement "
                    "skipped" % kind)
            return True
        if n not in (1, 2):
            lx.fail("'%s' takes a file name and an optional factor" % kind)
        if n == 2:
            lx.real(3)
        sc.warn(kind, lx.file, lx.line, "'%s' (a spectral curve) is not supported: statement "
                "skipped" % kind)
    elif k == 'd' and form == '-halo':
        if len(tok) != 3:
            lx.fail("'d -halo' takes 1 number, got %d" % n)
        lx.real(2)
        sc.warn('d -halo', lx.file, lx.line, "'d -halo' (view-dependent dissolve) is not "
                "supported: statement skipped")
    elif k == 'Km':
        sc.warn(k, lx.file, lx.line, "'Km' is not supported: statement skipped")
    elif k.startswith('map_') or k in ('bump', 'disp', 'decal', 'refl'):
        sc.warn(k, lx.file, lx.line, "texture maps are not supported: '%s' skipped (plain "
                "colours used)" % k)
    else:
        return False
    return True


def _mtl_statement(lx, sc, d):
    """src/mtl.c mtl_statement."""
    tok, k = lx.tok, lx.tok[0]
    if _mtl_unmodelled(lx, sc):
        return
    if k in ('Kd', 'Ks', 'Tf', 'Ke', 'Ka'):
        d[k.lower()] = _mtl_colour(lx)
        if k == 'Ka':
            d['ka_line'] = lx.line
        if k == 'Ke':
            for i in range(1, len(tok)):
                if lx.real(i) < 0:
                    lx.fail("'Ke' must be >= 0 (got %s)" % tok[i])
    elif k in ('Ni', 'd', 'Tr'):
        if len(tok) != 2:
            lx.fail("'%s' takes 1 number, got %d" % (k, len(tok) - 1))
        d[k.lower()] = lx.real(1)
        d['have_d'] = d['have_d'] or k == 'd'
    elif k == 'illum':
        if len(tok) != 2:
            lx.fail("'illum' takes 1 number, got %d" % (len(tok) - 1))
        v = lx.int(1)
        d['illum'] = v if 0 <= v < 10 else -1
        if d['illum'] < 0:
            sc.warn('illum %d' % v, lx.file, lx.line, "illum %d in material '%s' is %s: mapped as "
                    "if illum were absent" % (v, d['name'], 'not modelled (a shadow matte)'
                                              if v == 10 else 'not an MTL illumination model '
                                              '(0..10)'))
    elif k not in MTL_IGNORED:
        # as tinyobjloader and Blender do: skipped, once per kind, with a warning
        sc.warn(k, lx.file, lx.line, "unknown mtl statement '%s' in material '%s': skipped"
                % (k, d['name']))


def parse_mtl(sc, data, path):
    lx, d = Lex(data, path), None
    for tok in lx.lines():
        if tok[0] == 'newmtl':
            if len(tok) != 2:
                lx.fail("'newmtl' takes 1 name, got %d" % (len(tok) - 1))
            if len(tok[1].encode('utf-8', 'surrogateescape')) >= NAME_MAX:
                lx.fail("material name '%s' too long (max %d characters)" % (tok[1], NAME_MAX - 1))
            _mtl_finish(sc, d, path)
            d = {'name': tok[1], 'line': lx.line, 'kd': (0.0,) * 3, 'ks': (0.0,) * 3,
                 'ke': (0.0,) * 3, 'ka': (0.0,) * 3, 'ka_line': 0, 'tf': (1.0,) * 3, 'ni': 0.0,
                 'd': 1.0, 'tr': 0.0, 'have_d': False, 'illum': -1}
        elif d is None:
            lx.fail("'%s' before 'newmtl'" % tok[0])
        else:
            _mtl_statement(lx, sc, d)
    _mtl_finish(sc, d, path)


def _obj_counted(lx, lo, hi, text):
    n = len(lx.tok) - 1
    if n < lo or n > hi or (hi == 6 and n == 5):
        lx.fail("'%s' takes %s numbers, got %d" % (lx.tok[0], text, n))
    return lx.reals(1, n)


def parse_obj(sc, data, path, stack=None):
    """An .obj: its own v, vt, vn numbering; faces before any usemtl, or
    after one no mtllib defined, get the grey `default`."""
    lx, verts, nvt, nvn, mat = Lex(data, path), [], 0, 0, None
    nbase = len(sc.normals)  # an .obj includes nothing: its vn are contiguous
    for tok in lx.lines():
        k = tok[0]
        if k == 'v':
            v = _obj_counted(lx, 3, 6, '3, 4 or 6')
            check_coord(lx, v[0:3])
            verts.append(tuple(v[0:3]))
        elif k == 'vt':
            _obj_counted(lx, 1, 3, '1 to 3')
            nvt += 1
        elif k == 'vn':
            sc.normals.append(norm_big(_obj_counted(lx, 3, 3, '3')))
            nvn += 1
        elif k == 'f':
            mat = mat or default_material(sc)
            add_face(lx, verts, sc, mat, nvt, nvn, nbase)
        elif k == 'usemtl':
            if len(tok) != 2:
                lx.fail("'usemtl' takes 1 name, got %d" % (len(tok) - 1))
            mat = tok[1] if tok[1] in sc.materials else None
            if mat is None:
                sc.warn('usemtl', path, lx.line, "material '%s' is not defined (no mtllib defines "
                        "it): using the default material (diffuse grey 0.8)" % tok[1])
                mat = default_material(sc)
        elif k == 'mtllib':
            if len(tok) < 2:
                lx.fail("'mtllib' needs at least 1 file name")
            for name in tok[1:]:
                m = join(path, name)
                parse_mtl(sc, read_text(m, path, lx.line), m)
        elif k not in OBJ_IGNORED:
            lx.fail("unsupported obj statement '%s'" % k)


def frame_camera(sc):
    """src/scene.c scene_frame_camera: the default camera looks at the
    centre c of the geometry's bounding box from +z, y up, 40 degrees, at
    r / sin(20 degrees), r half the box's diagonal (in float, as mcpm)."""
    pts = [p for t in sc.tris.values() for tri in t for p in tri]
    for c, r, _ in sc.spheres:
        pts += [tuple(F32(x - r) for x in c), tuple(F32(x + r) for x in c)]
    lo = [min(p[k] for p in pts) for k in range(3)]
    hi = [max(p[k] for p in pts) for k in range(3)]
    c = tuple(F32(F32(lo[k] + hi[k]) * 0.5) for k in range(3))
    d = [F32(hi[k] - lo[k]) for k in range(3)]
    r = 0.5 * F32(math.sqrt(F32(F32(F32(d[0] * d[0]) + F32(d[1] * d[1])) + F32(d[2] * d[2]))))
    eye = (c[0], c[1], F32(c[2] + r / 0.34202014332566873))
    sc.camera = (eye, c, (0.0, 1.0, 0.0), 40.0)


def check_light(sc, path):
    """src/parse.c parse_check_light: something must emit (a point light of
    intensity 0 0 0 emits nothing; degenerate faces are never stored)."""
    if any(any(i) for _, i in sc.points) or any(any(sc.materials[n].emission) for n in sc.tris if sc.tris[n]) or \
            any(any(sc.materials[n].emission) for _, _, n in sc.spheres):
        return
    raise SceneError(path, 0, "no light in the scene (nothing emits: the image would be black); "
                     "add one in a scene file that includes this one ('include %s', then "
                     "'pointlight X Y Z I I I', or 'material lamp emissive R G B' and faces that "
                     "'use lamp'), or give the lamp's MTL material a Ke line (Ke R G B)"
                     % os.path.basename(path))


def read_scene(path, need_light=True):
    """The scene file at path and what it includes (a bare .obj is a scene
    too), or SceneError; a scene nothing lights is refused, as mcpm refuses
    it, unless need_light is False."""
    sc = Scene()
    if path.lower().endswith('.obj'):
        parse_obj(sc, read_text(path), path)
    else:
        parse_text(sc, read_text(path), path, [])
    if sc.ntris() + len(sc.spheres) == 0:
        raise SceneError(path, 0, 'scene has no geometry')
    warn_repeated_faces(sc, path)
    pts = [p for t in sc.tris.values() for tri in t for p in tri]
    for c, r, _ in sc.spheres:
        pts += [tuple(x - r for x in c), tuple(x + r for x in c)]
    pts += [p for p, _ in sc.points]
    ext = max(max(p[k] for p in pts) - min(p[k] for p in pts) for k in range(3))
    if not ext >= EXTENT_MIN:
        raise SceneError(path, 0, 'scene is only %g units wide (at least %g: products of three '
                         'coordinates would underflow): scale the scene up' % (ext, EXTENT_MIN))
    if sc.camera is None:
        frame_camera(sc)
        sc.warn('camera', path, 0, 'no camera: using camera %s (it frames the bounding box; a '
                'camera line or --camera EYE,LOOK,UP,FOV chooses another)'
                % ' '.join('%g' % x for x in sc.camera[0] + sc.camera[1] + sc.camera[2] +
                           (sc.camera[3],)))
    if need_light:
        check_light(sc, path)
    return sc


def _out(stream, text):
    stream.buffer.write((text + '\n').encode('utf-8', 'surrogateescape'))
    stream.flush()


def print_warnings(sc):
    for text, count in sc.warnings.values():
        _out(sys.stderr, text + (' (%d times)' % count if count > 1 else ''))


def main(argv):
    materials = bool(argv) and argv[0] == '--materials'
    argv = argv[1:] if materials else argv
    if not argv or argv[0].startswith('-'):
        sys.stderr.write('usage: python3 tools/ports/mcpm_scene.py [--materials] SCENE...\n')
        return 2
    rc = 0
    for path in argv:
        try:
            sc = read_scene(path, need_light=not materials)
        except SceneError as e:
            _out(sys.stdout, '%s: error: %s' % (path, e))
            rc = 2
            continue
        print_warnings(sc)
        if materials:  # as mcpm --materials names them: the scene line each became
            for n in sc.order:
                _out(sys.stdout, '%s: %s' % (path, sc.materials[n].line()))
            continue
        _out(sys.stdout, '%s: ok (%d triangles, %d spheres, %d point lights, %d materials)'
             % (path, sc.ntris(), len(sc.spheres), len(sc.points), len(sc.materials)))
    return rc


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
