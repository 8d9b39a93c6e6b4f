"""mcpm_lex.py -- the shared layer of tools/ports/mcpm_scene.py: files, lines,
numbers, face indices and the error value, as src/io.c, src/lex.c and
src/err.c have them (their limits are the constants below).  Errors are
SceneError values whose str() is mcpm's `file:line: message`.
"""
import math
import os
import re
import stat
import struct

READ_MAX = 1 << 30          # src/io.h IO_READ_MAX
LINE_MAX = 4096             # src/lex.h LEX_LINE_MAX
NUM_MAX = 1e15              # src/lex.h LEX_NUM_MAX
NAME_MAX = 64               # src/scene.h SCENE_NAME_MAX
MAX_RES = 16384             # src/scene.h SCENE_MAX_RES
COORD_MAX = 1e12            # src/scene.h SCENE_COORD_MAX
EXTENT_MIN = 1e-9           # src/scene.h SCENE_EXTENT_MIN
SPHERE_MIN_REL = 2.0 ** -13  # 1024 FLT_EPSILON, src/scene.h
MAX_DEPTH = 16              # src/parse.c PARSE_MAX_DEPTH


def F32(x):
    """x rounded to float, as mcpm's default build stores it."""
    return struct.unpack('<f', struct.pack('<f', x))[0]


def escape(s):
    """src/err.c err_escape: control characters as \\xNN, U+FEFF as \\ufeff."""
    out = []
    for ch in s:
        o = ord(ch)
        if ch == '\ufeff':
            out.append('\\ufeff')
        elif o < 0x20 or o == 0x7f:
            out.append('\\x%02x' % o)
        else:
            out.append(ch)
    return ''.join(out)


class SceneError(Exception):
    """A refused input: str() is mcpm's `file:line: message`."""

    def __init__(self, file, line, msg):
        self.file, self.line, self.msg = file, line, msg
        if file and line > 0:
            text = '%s:%d: %s' % (escape(file), line, escape(msg))
        elif file:
            text = '%s: %s' % (escape(file), escape(msg))
        else:
            text = escape(msg)
        Exception.__init__(self, text)

    def at(self, file, line):
        """src/err.c err_at: the same message at another location."""
        return SceneError(file, line, self.msg)


class Material:
    def __init__(self, name, kind, color=(1, 1, 1), ior=1.0, emission=(0, 0, 0), twosided=False):
        self.name, self.kind, self.color, self.ior = name, kind, tuple(color), ior
        self.emission, self.twosided = tuple(emission), twosided
        self.replaceable = False  # read from an MTL (or the OBJ default): a scene line wins

    def line(self):
        """src/materials.c write_kind: the scene line that makes it."""
        c, e = self.color, self.emission
        emits = any(x != 0 for x in e)
        if self.kind == 'diffuse' and emits and not any(x != 0 for x in c):
            t = 'emissive %g %g %g' % tuple(e)
        elif self.kind == 'glass':
            t = 'glass %g %g %g %g' % ((self.ior,) + tuple(c))
        else:
            t = '%s %g %g %g' % ((self.kind,) + tuple(c))
        if emits and not (self.kind == 'diffuse' and not any(x != 0 for x in c)):
            t += ' emit %g %g %g' % tuple(e)
        return 'material %s %s%s' % (self.name, t, ' twosided' if self.twosided else '')

    def same(self, o):
        """src/obj.c mat_same."""
        return (self.kind, self.ior, self.twosided, self.color, self.emission) == \
            (o.kind, o.ior, o.twosided, o.color, o.emission)


class Scene:
    def __init__(self):
        self.size = (256, 256)
        self.camera = None   # (eye, look, up, fov)
        self.materials = {}
        self.order = []      # material names in definition order
        self.tris = {}       # material name -> list of (v0, v1, v2)
        self.normals = []    # the OBJ `vn`, unit (or zero), in scene order
        self.tri_vn = {}     # material name -> per triangle of tris: (i, j, k) into normals, or None
        self.spheres = []    # (centre, radius, material name)
        self.points = []     # (position, intensity)
        self.warnings = {}   # kind -> [first message, count]
        self.have_size = False

    def ntris(self):
        return sum(len(t) for t in self.tris.values())

    def warn(self, kind, file, line, msg):
        w = self.warnings.setdefault(kind, [str(SceneError(file, line, 'warning: ' + msg)), 0])
        w[1] += 1


# ---- files (src/io.c io_read_file, src/lex.c lex_check_text) ---------------

def _kind(mode):
    return ('a directory' if stat.S_ISDIR(mode) else 'a character device' if stat.S_ISCHR(mode)
            else 'a block device' if stat.S_ISBLK(mode) else 'a FIFO' if stat.S_ISFIFO(mode)
            else 'a socket' if stat.S_ISSOCK(mode) else 'not a regular file')


def _check_stat(st, path):
    if not stat.S_ISREG(st.st_mode):
        raise SceneError('', 0, "cannot read '%s': %s, not a regular file"
                         % (path, _kind(st.st_mode)))
    if st.st_size > READ_MAX:
        raise SceneError('', 0, "'%s' is too large: %d bytes (the limit is %d)"
                         % (path, st.st_size, READ_MAX))


def read_bytes(path):
    """A regular file of at most READ_MAX bytes, checked before it is
    opened and again on the open descriptor (swapped in between)."""
    try:
        _check_stat(os.stat(path), path)
        fd = os.open(path, os.O_RDONLY | getattr(os, 'O_NONBLOCK', 0) | getattr(os, 'O_NOCTTY', 0))
    except OSError as e:
        raise SceneError('', 0, "cannot open '%s': %s" % (path, e.strerror))
    try:
        _check_stat(os.fstat(fd), path)
        chunks, n = [], 0
        while n <= READ_MAX:
            b = os.read(fd, min(1 << 20, READ_MAX + 1 - n))
            if not b:
                break
            chunks.append(b)
            n += len(b)
        if n > READ_MAX:
            raise SceneError('', 0, "'%s' is too large: more than %d bytes (the limit)"
                             % (path, READ_MAX))
        return b''.join(chunks)
    except OSError as e:
        raise SceneError('', 0, "cannot read '%s': %s" % (path, e.strerror))
    finally:
        os.close(fd)


def check_text(data, file):
    """UTF-16, NUL bytes and lone CRs, as lex_check_text."""
    if data[:2] in (b'\xff\xfe', b'\xfe\xff'):
        raise SceneError(file, 1, 'file is UTF-16 (byte-order mark %02X %02X); save it as UTF-8'
                         % (data[0], data[1]))
    pairs = min(len(data) // 2, 64)
    if b'\0' in data and pairs >= 2:
        z0 = sum(1 for k in range(0, 2 * pairs, 2) if data[k] == 0)
        z1 = sum(1 for k in range(1, 2 * pairs, 2) if data[k] == 0)
        if (z0 == pairs and z1 == 0) or (z1 == pairs and z0 == 0):
            raise SceneError(file, 1, 'file looks like UTF-16 (NUL bytes between ASCII '
                             'characters); save it as UTF-8')
    m = re.search(b'\0|\r(?=[^\r\n])', data)
    if m:
        line = data.count(b'\n', 0, m.start()) + 1
        if m.group() == b'\0':
            raise SceneError(file, line, 'nul byte in file')
        raise SceneError(file, line, 'line ends in a lone CR (classic Mac OS line endings); '
                         'use LF or CRLF')


def read_text(path, efile='', eline=0):
    """src/obj.c obj_read_text: the checked bytes of a file; read errors
    are reported at (efile, eline), the including line."""
    try:
        data = read_bytes(path)
    except SceneError as e:
        raise e.at(efile, eline) if efile else e
    check_text(data, path)
    return data


# ---- lines and numbers (src/lex.c) -------------------------------------------

_SPACE = re.compile(b'[ \t\r\v\f]+')
_NUMBER = re.compile(r'[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?\Z')
_INTEGER = re.compile(r'[+-]?[0-9]+\Z')
# what C's strtod reads whole (parse.c first_word tells words from numbers)
STRTOD = re.compile(r'[+-]?(([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|0[xX]([0-9a-fA-F]+\.?'
                     r'[0-9a-fA-F]*|\.[0-9a-fA-F]+)([pP][+-]?[0-9]+)?|(?i:inf(inity)?|nan'
                     r'(\([0-9A-Za-z_]*\))?))\Z')


class Lex:
    """The lines of one file's text: tokens as str (undecodable bytes kept
    as surrogates), numbered from 1; lex_next's rules."""

    def __init__(self, data, file):
        if data.startswith(b'\xef\xbb\xbf'):
            data = data[3:]
        self.data, self.file, self.line, self.tok = data, file, 0, []

    def lines(self):
        for i, raw in enumerate(self.data.split(b'\n'), 1):
            self.line = i
            if raw.endswith(b'\r'):
                raw = raw[:-1]
            if len(raw) > LINE_MAX:
                self.fail('line too long (more than %d characters)' % LINE_MAX)
            raw = raw.split(b'#', 1)[0]
            self.tok = [t.decode('utf-8', 'surrogateescape') for t in _SPACE.split(raw) if t]
            if self.tok:
                yield self.tok

    def fail(self, msg):
        raise SceneError(self.file, self.line, msg)

    def real(self, i):
        """lex_real: a finite number of magnitude <= 1e15, rounded to float."""
        t = self.tok[i]
        if not _NUMBER.match(t):
            self.fail("number expected, got '%s'" % t)
        d = float(t)
        if not abs(d) <= NUM_MAX:
            self.fail("number out of range '%s' (magnitude must be <= 1e15)" % t)
        return struct.unpack('<f', struct.pack('<f', d))[0]

    def reals(self, first, n):
        return [self.real(first + k) for k in range(n)]

    def int(self, i):
        t = self.tok[i]
        if not _INTEGER.match(t):
            self.fail("integer expected, got '%s'" % t)
        v = int(t)
        if abs(v) > 2147483647:
            self.fail("integer out of range '%s'" % t)
        return v


_PART = re.compile(r'[+-]?[0-9]+')


def _face_split(t):
    """lex.c face_split: ([value or None] x 3, [text] x 3), or None."""
    idx, txt, p, nslash = [None, None, None], ['', '', ''], 0, 0
    for part in range(3):
        m = _PART.match(t, p)
        if m:
            idx[part], txt[part], p = int(m.group()), m.group(), m.end()
        if p >= len(t) or t[p] != '/':
            break
        nslash, p = nslash + 1, p + 1
    if (p != len(t) or idx[0] is None or nslash > 2 or (nslash == 1 and idx[1] is None)
            or (nslash == 2 and idx[2] is None)):
        return None
    return idx, txt


def _resolve(i, n):
    return i - 1 if 0 < i <= n else n + i if i < 0 and -i <= n else -1


def face_index(lx, k, nv, nvt, nvn):
    t = lx.tok[k]
    f = _face_split(t)
    if f is None:
        lx.fail("face index expected, got '%s'" % t)
    idx, txt = f
    if 0 in idx:
        lx.fail("face index 0 is invalid (indices start at 1) in '%s'" % t)
    if idx[1] is not None and nvt >= 0 and _resolve(idx[1], nvt) < 0:
        lx.fail('texture index %s out of range (have %d texture coordinates)' % (txt[1], nvt))
    if idx[2] is not None and nvn >= 0 and _resolve(idx[2], nvn) < 0:
        lx.fail('normal index %s out of range (have %d normals)' % (txt[2], nvn))
    r = _resolve(idx[0], nv)
    if r < 0:
        lx.fail('face index %s out of range (have %d vertices)' % (txt[0], nv))
    return r, (_resolve(idx[2], nvn) if idx[2] is not None and nvn >= 0 else -1)


def norm_big(v):
    """src/vec.h v3_norm_big: unit, by way of the largest component when
    |v|^2 would overflow or underflow; zero stays zero."""
    d = sum(x * x for x in v)
    if not 1e-30 < d < 1e30:
        m = max(abs(x) for x in v)
        if m == 0:
            return tuple(v)
        v = [x / m for x in v]
        d = sum(x * x for x in v)
    return tuple(x / math.sqrt(d) for x in v)


def _tri_vn(sc, n):
    """src/scene.c scene_set_tri_normals: the corners' scene normals, or
    None (flat) if a corner has none or one of them is zero."""
    if min(n) < 0 or any(not any(sc.normals[i]) for i in n):
        return None
    return tuple(n)


def add_face(lx, verts, sc, mat, nvt=-1, nvn=-1, nbase=-1):
    """lex_face: every index checked, then the fan (I, J, K), (I, K, L), ...
    without the triangles whose cross product is exactly zero; local
    normal k is scene normal nbase + k (nbase < 0: no normals)."""
    if len(lx.tok) < 4:
        lx.fail("'%s' needs at least 3 vertices, got %d" % (lx.tok[0], len(lx.tok) - 1))
    idx = [face_index(lx, k, len(verts), nvt, nvn) for k in range(1, len(lx.tok))]
    vn = [nbase + n if nbase >= 0 and n >= 0 else -1 for _, n in idx]
    for j in range(1, len(idx) - 1):
        a, b, c = verts[idx[0][0]], verts[idx[j][0]], verts[idx[j + 1][0]]
        e1 = [b[k] - a[k] for k in range(3)]
        e2 = [c[k] - a[k] for k in range(3)]
        n = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
             e1[0] * e2[1] - e1[1] * e2[0])
        if n != (0.0, 0.0, 0.0):
            sc.tris.setdefault(mat, []).append((a, b, c))
            sc.tri_vn.setdefault(mat, []).append(_tri_vn(sc, (vn[0], vn[j], vn[j + 1])))


def warn_repeated_faces(sc, path):
    """The exact part of src/overlap.c overlap_warn: faces with the same three
    positions in the same cyclic order, whatever their indices, are kept
    and reported once with their count."""
    keys = set()
    n = 0
    for tri in (t for ts in sc.tris.values() for t in ts):
        r = 0
        for j in (1, 2):
            if tri[j] < tri[r]:
                r = j
        key = tuple(tri[(r + j) % 3] for j in range(3))
        n += key in keys
        keys.add(key)
    if n:
        sc.warn('repeated face', path, 0, '%d face%s an earlier face exactly (same three '
                'vertices, same winding); all are kept, as the file says: rays see the first copy'
                % (n, ' repeats' if n == 1 else 's repeat'))


def check_coord(lx, p):
    """src/scene.c scene_check_coord."""
    m = max(abs(x) for x in p)
    if not m <= COORD_MAX:
        lx.fail('coordinate %g beyond the geometry limit %g (the intersection tests would '
                'overflow): scale the scene down' % (m, COORD_MAX))


def add_material(sc, m, file, line):
    """src/parse.c d_material / mat_replace: a scene material replaces an
    MTL's (or the OBJ default) in place, and its warnings are withdrawn."""
    old = sc.materials.get(m.name)
    if old is not None and not old.replaceable:
        raise SceneError(file, line, "material '%s' already defined" % m.name)
    if old is None:
        sc.order.append(m.name)
    else:
        i = sc.order.index(m.name)
        sc.warnings.pop('map #%d' % i, None)
        sc.warnings.pop('Ka #%d' % i, None)
        sc.warn('replaced', file, line, "material '%s' replaces the definition read from an MTL "
                "file" % m.name)
    sc.materials[m.name] = m


def default_material(sc):
    """The grey of faces without a (known) usemtl: src/obj.c obj_default_mat."""
    if 'default' not in sc.materials:
        m = Material('default', 'diffuse', (F32(0.8),) * 3)
        m.replaceable = True
        sc.materials['default'] = m
        sc.order.append('default')
    return 'default'


def join(base, rel):
    """src/obj.c obj_path_join: rel from base's folder, as is if absolute."""
    return rel if rel.startswith('/') else os.path.join(os.path.dirname(base), rel)
