#!/bin/sh
# crosscheck.sh -- mcpm against an independent renderer, Blender's Cycles
# (make crosscheck; docs/verification.md, "Cross-check against Cycles").
#
#   sh tools/ports/crosscheck.sh [BUILD]          full: 128 px wide, 512 spp, 10-20 min
#   CROSSCHECK_QUICK=1 sh tools/ports/crosscheck.sh [BUILD]   CI: 32 px, 64 spp, pt only,
#                                                       under 2 minutes
#   CROSSCHECK_SCENES="calib cornell" ...               a subset
#   BLENDER_ARGS="--emission twosided" ...              more blender_import.py options
#   MCPM_ARGS="--shading-normals off" ...               more mcpm options
#   CROSSCHECK_SCENES=smooth ...                        tests/crosscheck/smooth.scene, a
#                                                       smooth (vn) mesh; not in the default set
#
# For each scene it renders Cycles (tools/ports/blender_import.py), mcpm --algo pt
# and mcpm --algo hybrid at the same budget (samples per pixel = 2 x mcpm's
# iterations at --spp 2), each twice with seeds 1 and 2, and runs
# build/compare in its two-halves mode on named regions (fractions of the
# image, so every size works).  It prints one table row per region and
# algorithm -- Cycles' mean, mcpm's relative difference and z-score (the
# channel with the largest |z|), and the smallest difference the noise lets
# the test see there -- and closes with the median of that over the
# counted rows and "crosscheck: N passed, N failed".
#
# Cycles 3.4 samples a triangle light by solid angle for receivers near its
# plane, and that sampler reads dark there (up to 6 % on diffuse's back
# wall under the lamp, docs/verification.md).  So the counted comparisons
# use Cycles with its lights cut small (--split-lights 1e-4 of the scene's
# size: sampled by area, exact), and the full version also renders diffuse and cornell as a
# new user would (whole lamp triangles) and reports those grazing regions
# in their own table, not counted.
#
# Region classes:
#   main     must agree within noise (counted);
#   grazing  walls that see the lamp at a grazing angle: counted against
#            split-light Cycles, and in the full version also shown against
#            whole-triangle Cycles (not counted);
#   caustic  counted, but skipped by the quick version: at 64 spp a path
#            traced caustic is too heavy-tailed for a two-halves variance;
#   calib    tests/crosscheck/calib.scene: Cycles and mcpm each against the
#            closed form, and against each other (counted).
# Significance: each build/compare call tests its regions x 3 channels at
# SIG overall (Bonferroni); the closed-form check likewise.  With noise
# alone the probability that any counted verdict fails is at most
# SIG x (number of calls), printed at the end.  The hybrid's photon pixels
# are correlated, which makes its z-scores too large (tools/user/compare.c).
# Needs blender (installed with apt-get when missing, as root); the closed
# form runs in python3, or in Blender's own Python where there is none.
set -eu
BUILD=${1:-build}
cd "$(dirname "$0")/../.."
# The quick version compares mcpm pt only: at 32 iterations the hybrid's
# photon estimate still carries its progressive (kernel) bias, several per
# cent next to caustics, which is bias, not noise (README, "Limitations").
if [ "${CROSSCHECK_QUICK:-0}" = 1 ]; then
    WIDTH=32 SPP=64 SIG=1e-4 ALGOS=pt OUT=$BUILD/crosscheck-quick WHOLE=""
    # a 64 x 32 sphere is 2e-3 short in area, far below this budget's noise
    # (1-3 % a region), and builds in a tenth of the time
    BLENDER_ARGS="--sphere-segments 64 ${BLENDER_ARGS:-}"
    SCENES=${CROSSCHECK_SCENES:-calib diffuse cornell ring shapes}
else
    WIDTH=128 SPP=512 SIG=1e-4 ALGOS="pt hybrid" OUT=$BUILD/crosscheck WHOLE="diffuse cornell"
    SCENES=${CROSSCHECK_SCENES:-calib diffuse cornell ring shapes}
fi
mkdir -p "$OUT"
# --split-lights, relative to a scene's size (its bounding-box diagonal):
# 1e-4 of the 9.6-unit box of cornell and diffuse is the 0.001 the
# measurements in docs/verification.md used.
SPLIT=1e-4


scene_file() {
    case $1 in
    calib | diffuse_sublamp | smooth) echo tests/crosscheck/$1.scene ;;
    *) echo scenes/$1.scene ;;
    esac
}

# Regions: scene class name x0 y0 x1 y1, fractions of the image width and
# height, rows from the top.  Chosen on 512-pixel renders to lie inside one
# surface, away from edges (the photon part's edge bias) and from
# silhouettes.
regions() {
    cat <<'EOF'
calib calib square_back_0 0.05 0.42 0.33 0.58
calib calib square_inner_column_0 0.359375 0.40625 0.375 0.59375
calib calib square_outer_column 0.375 0.40625 0.390625 0.59375
calib calib ball_Le 0.80 0.47 0.87 0.53
calib calib floor_between 0.44 0.44 0.56 0.56
calib calib floor_front_of_square 0.12 0.81 0.25 0.94
calib calib floor_by_ball 0.75 0.75 0.90 0.90
calib calib floor_corner 0.87 0.03 0.97 0.13
box lamp lamp_Le 0.44 0.125 0.56 0.145
box main ceiling_left 0.22 0.05 0.38 0.17
box main ceiling_right 0.62 0.05 0.78 0.17
box main floor_front 0.22 0.84 0.45 0.97
box main red_wall_low 0.03 0.45 0.17 0.75
box main green_wall_low 0.83 0.45 0.97 0.75
box grazing back_wall_under_ceiling 0.40 0.215 0.60 0.24
box grazing back_wall_upper 0.40 0.24 0.60 0.30
box grazing red_wall_upper 0.03 0.10 0.17 0.25
box grazing green_wall_upper 0.83 0.10 0.97 0.25
diffuse grazing back_wall_middle 0.50 0.30 0.75 0.45
diffuse main back_wall_low 0.50 0.48 0.75 0.62
diffuse main tall_block_front 0.28 0.50 0.42 0.75
diffuse main short_block_front 0.58 0.72 0.75 0.95
cornell grazing back_wall_middle 0.30 0.30 0.70 0.45
cornell main back_wall_low 0.30 0.48 0.70 0.58
cornell main mirror_sphere 0.28 0.66 0.44 0.78
cornell main glass_sphere 0.58 0.66 0.74 0.78
cornell caustic caustic_under_glass 0.62 0.87 0.78 0.95
ring main floor_far 0.35 0.05 0.65 0.18
ring main floor_near 0.15 0.85 0.85 0.98
ring main floor_inside_ring 0.40 0.40 0.60 0.52
ring caustic cardioid_caustic 0.44 0.58 0.56 0.67
shapes main ground_front 0.10 0.85 0.90 0.98
shapes main clay_sphere 0.05 0.42 0.20 0.58
shapes main glass_sphere 0.38 0.36 0.62 0.50
shapes main gold_sphere 0.75 0.32 0.95 0.42
shapes main blue_cube 0.72 0.62 0.92 0.78
shapes main green_glass_cube 0.20 0.62 0.35 0.72
shapes main sky_black 0.05 0.02 0.30 0.10
smooth main octahedron_upper_left 0.40 0.25 0.48 0.42
smooth main octahedron_upper_right 0.52 0.25 0.60 0.42
smooth main octahedron_lower 0.42 0.55 0.58 0.66
smooth main floor_front 0.10 0.85 0.90 0.97
EOF
}

# The region lines of scene $1 and class $2 (diffuse, diffuse_sublamp and
# cornell share the box's).
scene_regions() {
    regions | awk -v s="$1" -v c="$2" '
        { t = $1; k = $2 }
        (t == s || (t == "box" && (s == "diffuse" || s == "diffuse_sublamp" || s == "cornell")) ||
         (t == "diffuse" && s == "diffuse_sublamp")) && (k == c || (c == "main" && k == "lamp"))'
}

# --rect arguments for region lines on stdin, image W x H.
rects() {
    awk -v W="$1" -v H="$2" '{
        x0 = int($4 * W + 0.5); y0 = int($5 * H + 0.5); x1 = int($6 * W + 0.5); y1 = int($7 * H + 0.5)
        if (x1 <= x0) x1 = x0 + 1
        if (y1 <= y0) y1 = y0 + 1
        printf " --rect %d,%d,%d,%d", x0, y0, x1, y1 }'
}

# Image size of a render of scene file $1 WIDTH wide, in the scene's aspect
# (calib.scene keeps its 64 x 64: its edge columns fall on pixel borders).
image_size() {
    awk -v W="$WIDTH" -v f="$1" '$1 == "size" { w = $2; h = $3 } END {
        if (f ~ /calib/) { print w "x" h; exit }
        if (!w) { w = 256; h = 256 }
        printf "%dx%d\n", W, int(W * h / w + 0.5) }' "$1"
}

# One Cycles render of scene file $1 to $2 with seed $3 (and more
# blender_import.py options after it).
cycles() {
    f=$1 out=$2 seed=$3
    shift 3
    # shellcheck disable=SC2086
    blender -b --factory-startup --python tools/ports/blender_import.py -- "$f" "$out" "$SPP" \
        --size "$(image_size "$f")" --seed "$seed" "$@" ${BLENDER_ARGS:-} >"$out.log" 2>&1 || {
        echo "crosscheck: blender failed on $f (see $out.log)"
        return 1
    }
}

# Render scene $1 (short name) with Cycles (lights split; whole as well for
# the scenes in $WHOLE), mcpm pt and mcpm hybrid, seeds 1 and 2, into
# $OUT/NAME.{cycles,cycles_whole,pt,hybrid}.SEED.pfm.
render_scene() {
    f=$(scene_file "$1")
    sz=$(image_size "$f")
    for seed in 1 2; do
        cycles "$f" "$OUT/$1.cycles.$seed.pfm" "$seed" --split-lights "$SPLIT"
        case " $WHOLE " in
        *" $1 "*) cycles "$f" "$OUT/$1.cycles_whole.$seed.pfm" "$seed" ;;
        esac
        for algo in $ALGOS; do
            # shellcheck disable=SC2086
            "$BUILD/mcpm" --quiet --algo "$algo" --seed "$seed" --size "$sz" --spp 2 \
                --iterations $((SPP / 2)) ${MCPM_ARGS:-} -o "$OUT/$1.$algo.$seed.pfm" "$f"
        done
    done
}

# One table row per region from build/compare's output on stdin: the
# channel with the largest |z|; region names in $1 (space-separated).  The
# column `detect` is the smallest |mcpm - Cycles| / Cycles that call's test
# flags in that channel: its critical |z| (compare's closing line) times
# the relative standard error |rel / z| ("-" where the two agree exactly).
rows() {
    awk -v names="$1" -v scene="$2" -v cls="$3" -v algo="$4" '
        BEGIN { n = split(names, nm, " ") }
        /^region / { k++; best[k] = -1 }
        /^  [RGB]: / {
            b = $5; rel = $7; z = $9; v = $10; az = z < 0 ? -z : z
            sumb[k] += b / 3
            if (az > best[k]) { best[k] = az; r[k] = rel; zz[k] = z; vv[k] = v }
        }
        /\(\|z\| > / { zc = $0; sub(/.*\|z\| > /, "", zc); zc += 0 }
        END {
            for (i = 1; i <= k; i++) {
                rr = r[i] + 0; rr = rr < 0 ? -rr : rr; a = zz[i] < 0 ? -zz[i] : zz[i]
                d = a > 0 && zc > 0 ? sprintf("%.3f%%", zc * rr / a) : "-"
                printf "%-16s %-8s %-26s %-7s %11.5g %9s %7s %8s  %s\n", scene, cls, nm[i], algo,
                    sumb[i], r[i], zz[i], d, vv[i] == "consistent" ? "ok" : "INCONSISTENT"
            }
        }'
}

# Compare mcpm ($2 = pt | hybrid) with Cycles ($4 = cycles | cycles_whole)
# on scene $1's regions of class $3; rows to stdout.
compare_scene() {
    f=$(scene_file "$1")
    sz=$(image_size "$f")
    w=${sz%x*} h=${sz#*x}
    lines=$(scene_regions "$1" "$3")
    [ -n "$lines" ] || return 0
    names=$(printf '%s\n' "$lines" | awk '{ printf "%s ", $3 }')
    r=$(printf '%s\n' "$lines" | rects "$w" "$h")
    o="$OUT/$1.$2.$3.$4"
    # shellcheck disable=SC2086
    "$BUILD/compare" --sig "$SIG" --halves "$OUT/$1.$2.2.pfm" "$OUT/$1.$4.2.pfm" $r \
        --zmap "$o.zmap.png" "$OUT/$1.$2.1.pfm" "$OUT/$1.$4.1.pfm" >"$o.txt" || true
    rows "$names" "$1" "$3" "$2" <"$o.txt"
    [ "$4" = cycles_whole ] || CALLS=$((CALLS + 1))
}

# calib.py: calib.scene's closed form, and each renderer against it.
calib_py() {
    cat <<'PY'
import math, struct, sys
argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
out, sig = argv[0], float(argv[1])
with open(out + "/calib.regions") as f:
    regs = [l.split() for l in f if l.strip()]
W = H = 64
SQ = [(-1.5, 1, -0.375), (-0.375, 1, -0.375), (-0.375, 1, 0.375), (-1.5, 1, 0.375)]
C, R, LE_SQ, LE_B, RHO = (1.0, 1.0, 0.0), 0.3, 4.0, 3.0, 0.5
PL, I_P = (0.0, 0.5, 1.0), 0.5  # the point light

def lambert(q):  # E / Le at floor point q (normal +y), Lambert polygon formula
    s = 0.0
    for i in range(4):
        a = [SQ[i][k] - q[k] for k in range(3)]
        b = [SQ[(i + 1) % 4][k] - q[k] for k in range(3)]
        la, lb = math.sqrt(sum(x * x for x in a)), math.sqrt(sum(x * x for x in b))
        a, b = [x / la for x in a], [x / lb for x in b]
        g = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        lg = math.sqrt(sum(x * x for x in g))
        s += math.atan2(lg, sum(a[k] * b[k] for k in range(3))) * g[1] / lg
    return 0.5 * abs(s)

def radiance(sx, sy):  # the ray (sx, -1, -sy) from (0, 4, 0)
    d = (sx, -1.0, -sy)
    oc = (0 - C[0], 4 - C[1], 0 - C[2])
    bb = sum(d[k] * oc[k] for k in range(3))
    cc = sum(x * x for x in oc) - R * R
    aa = sum(x * x for x in d)
    if bb * bb - aa * cc >= 0:
        return LE_B
    if -1.5 <= 3 * sx <= -0.375 and -0.375 <= -3 * sy <= 0.375:
        return 0.0  # the square seen from its back
    q = (4 * sx, 0.0, -4 * sy)
    dd = math.sqrt(sum((C[k] - q[k]) ** 2 for k in range(3)))
    dp = math.sqrt(sum((PL[k] - q[k]) ** 2 for k in range(3)))
    e = LE_SQ * lambert(q) + LE_B * math.pi * (R / dd) ** 2 * (C[1] / dd) + I_P * PL[1] / dp ** 3
    return RHO / math.pi * e

def pixel(px, py, n=8):
    s = 0.0
    for j in range(n):
        for i in range(n):
            sx = (2 * (px + (i + 0.5) / n) / W - 1) * 0.5
            sy = (1 - 2 * (py + (j + 0.5) / n) / H) * 0.5
            s += radiance(sx, sy)
    return s / (n * n)

def pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    head = data.split(b"\n", 3)
    w, h = map(int, head[1].split())
    px = struct.unpack("<%df" % (w * h * 3), head[3][:w * h * 12])
    return lambda x, y: sum(px[3 * ((h - 1 - y) * w + x) + k] for k in range(3)) / 3

def zcrit(p):
    lo, hi = 0.0, 40.0
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if math.erfc(mid / math.sqrt(2)) > p else (lo, mid)
    return (lo + hi) / 2

zc = zcrit(sig / (2 * len(regs)))
imgs = {r: (pfm("%s/calib.%s.1.pfm" % (out, r)), pfm("%s/calib.%s.2.pfm" % (out, r)))
        for r in ("cycles", "pt")}
for reg in regs:
    f = [float(x) for x in reg[3:7]]
    x0, y0, x1, y1 = [int(f[k] * (W if k % 2 == 0 else H) + 0.5) for k in range(4)]
    cells = [(x, y) for y in range(y0, y1) for x in range(x0, x1)]
    want = sum(pixel(x, y) for x, y in cells) / len(cells)
    for r in ("cycles", "pt"):
        a, b = imgs[r]
        m = sum((a(x, y) + b(x, y)) / 2 for x, y in cells) / len(cells)
        se = math.sqrt(sum(((a(x, y) - b(x, y)) / 2) ** 2 for x, y in cells)) / len(cells)
        z = (m - want) / se if se > 0 else (0.0 if m == want else float("inf"))
        rel = "%+.3f%%" % (100 * (m / want - 1)) if want else ("%+.2g" % m)
        det = "%.3f%%" % (100 * zc * se / want) if want and se > 0 else "-"
        ok = "ok" if abs(z) <= zc else "INCONSISTENT"
        print("ROW %-16s %-8s %-26s %-7s %11.5g %9s %+7.2f %8s  %s" %
              ("calib", "closed", reg[2], r, want, rel, z, det, ok))
PY
}

# tests/crosscheck/calib.scene against its closed form: rows for Cycles and
# mcpm pt (channel mean, standard error from the two seeds).  The script
# runs in python3 where there is one, else in Blender's own Python (Debian's
# blender does not pull in python3).
calib_closed_form() {
    regions | awk '$2 == "calib"' >"$OUT/calib.regions"
    calib_py >"$OUT/calib.py"
    if command -v python3 >/dev/null 2>&1; then
        python3 "$OUT/calib.py" "$OUT" "$SIG"
    else
        blender -b --factory-startup --python-exit-code 1 --python "$OUT/calib.py" -- "$OUT" "$SIG"
    fi | sed -n 's/^ROW //p'
}

hdr=$(printf '%-16s %-8s %-26s %-7s %11s %9s %7s %8s  %s' scene class region algo \
    cycles_mean rel_diff z detect verdict)
legend() {
    echo "columns: algo = the mcpm algorithm compared ('closed' rows: the renderer, cycles or pt);"
    echo "  cycles_mean = Cycles' mean over the region, R, G, B averaged ('closed' rows: the"
    echo "  closed form); rel_diff = (mcpm - Cycles) / Cycles in the channel of largest |z|"
    echo "  ('closed' rows: the renderer against the closed form); z = that difference over its"
    echo "  standard error (from the two seeds' halves); detect = the smallest |rel_diff| this"
    echo "  noise flags in that channel (critical |z| x the relative standard error)"
}

# What the noise lets through: the detectable relative error of the rows of
# table $1 (column 8), median and range; an error smaller than a row's
# passes unseen there.
detect_summary() {
    awk '$8 != "-" { d[++n] = $8 + 0 }
        END {
            if (!n) exit
            for (i = 2; i <= n; i++) {
                v = d[i]
                for (j = i - 1; j >= 1 && d[j] > v; j--) d[j + 1] = d[j]
                d[j + 1] = v
            }
            m = n % 2 ? d[(n + 1) / 2] : (d[n / 2] + d[n / 2 + 1]) / 2
            printf "its noise detects a relative error of %.2g%% (median of %d counted rows; " \
                "%.2g%% to %.2g%%): a smaller one passes unseen\n", m, n, d[1], d[n]
        }' "$1"
}

# CROSSCHECK_TABLE=FILE: only the table of one build/compare output FILE, as
# region r1, r2, ... of scene "table" (tests/tools/test_compare.c reads it); no
# render.
if [ -n "${CROSSCHECK_TABLE:-}" ]; then
    n=$(grep -c '^region ' "$CROSSCHECK_TABLE" || true)
    legend
    echo "$hdr"
    rows "$(seq -f 'r%g' 1 "$n" | tr '\n' ' ')" table main pt <"$CROSSCHECK_TABLE" | tee "$OUT/table.only"
    detect_summary "$OUT/table.only"
    exit 0
fi

if ! command -v blender >/dev/null 2>&1; then
    echo "crosscheck: installing Debian's blender (apt-get)"
    DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 update -qq
    DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq blender >/dev/null
fi
[ -x "$BUILD/mcpm" ] && [ -x "$BUILD/compare" ] || make -j2 BUILD="$BUILD" all >/dev/null

CALLS=0
t0=$(date +%s)
for s in $SCENES; do
    render_scene "$s"
done
t1=$(date +%s)
table=$OUT/table.txt
grazing=$OUT/grazing.txt
: >"$table"
: >"$grazing"
for s in $SCENES; do
    if [ "$s" = calib ]; then
        calib_closed_form >>"$table"
        CALLS=$((CALLS + 1))
    fi
    for algo in $ALGOS; do
        for cls in main grazing calib caustic; do
            [ "$cls" = caustic ] && [ "${CROSSCHECK_QUICK:-0}" = 1 ] && continue
            compare_scene "$s" "$algo" "$cls" cycles >>"$table"
        done
        case " $WHOLE " in
        *" $s "*) compare_scene "$s" "$algo" grazing cycles_whole >>"$grazing" ;;
        esac
    done
done
echo
echo "mcpm against Cycles ($(blender --version 2>/dev/null | head -n 1)), ${WIDTH} px wide, $SPP spp"
echo "(Cycles with --split-lights $SPLIT, relative to each scene's size)"
legend
echo "$hdr"
cat "$table"
if [ -n "$WHOLE" ]; then
    echo
    echo "grazing regions against Cycles with whole lamp triangles, as a new user renders them"
    echo "(Cycles 3.4's solid-angle light sampling reads dark there; not counted):"
    echo "$hdr"
    cat "$grazing"
fi
pass=$(grep -c ' ok$' "$table" || true)
fail=$(grep -c 'INCONSISTENT$' "$table" || true)
gbad=$(grep -c 'INCONSISTENT$' "$grazing" || true)
echo
[ -z "$WHOLE" ] || echo "grazing, whole lamp triangles: $gbad of $(wc -l <"$grazing") beyond noise"
echo "renders $((t1 - t0)) s, total $(($(date +%s) - t0)) s; $CALLS comparisons at significance $SIG each:"
echo "P(a counted verdict fails by noise alone) <= $(awk -v c="$CALLS" -v s="$SIG" 'BEGIN { print c * s }')"
detect_summary "$table"
echo "crosscheck: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
