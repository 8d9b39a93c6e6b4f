#!/bin/sh
# tools/ports/onefile.sh -- print the whole program as one C file, for porters
# (after Lua's onelua.c and the SQLite amalgamation).  `make onefile` runs
#     sh tools/ports/onefile.sh > build/mcpm-onefile.c
# and compiles the result with the usual flags, no -Isrc needed.
#
# Layout of the output:
#   1. #define _POSIX_C_SOURCE 200809L (before any system header);
#   2. every src/*.h, ordered so that each comes after the headers it
#      #includes (a topological sort on their #include "..." lines; ties
#      broken alphabetically, so the output is reproducible);
#   3. every src/*.c except main.c, alphabetically, then src/main.c.
# Local #include "x.h" lines become comments (same line count, so the
# #line markers keep compiler messages pointing at src/NAME.c:LINE); the
# include guards make the headers' second appearance harmless.  Macros a
# .c file #defines (and no header does) are #undef'd after that file, so
# two modules may use the same private macro name.
#
# What cannot be fixed mechanically: file-scope `static` functions/objects
# and struct/union/enum tags defined in a .c file share one namespace in the
# amalgamation.  Modules keep those names unique (the module prefix is the
# easy way); this script warns on stderr about every name defined in more
# than one .c file.  The output is still printed; the compiler will stop.
#
# POSIX sh + sed + awk + sort only.  Exit status 1 on a missing header or
# an include cycle (nothing useful is printed then).
set -eu

cd "$(dirname "$0")/../.."
me="tools/ports/onefile.sh"

[ -d src ] || { echo "$me: no src/ directory" >&2; exit 1; }

# The "x.h" names a file includes, in order.
local_includes() {
    sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$1"
}

# Macro names #defined at the start of a line in the given files.
defined_macros() {
    sed -n 's/^[[:space:]]*#[[:space:]]*define[[:space:]][[:space:]]*\([A-Za-z_][A-Za-z0-9_]*\).*/\1/p' "$@" |
        LC_ALL=C sort -u
}

# Print one file: a #line marker, its text with local includes commented out.
emit() {
    printf '\n#line 1 "%s"\n' "$1"
    sed 's|^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*|/* (amalgamated) #include "\1" */|' "$1"
}

# ---- 1. headers in dependency order (Kahn's algorithm, one pass per level)
remaining=""
for f in src/*.h; do
    if [ -f "$f" ]; then
        remaining="$remaining ${f#src/}"
    fi
done
emitted=" "
order=""
while [ -n "$remaining" ]; do
    progress=0
    left=""
    for h in $remaining; do
        ready=1
        for d in $(local_includes "src/$h"); do
            if [ ! -f "src/$d" ]; then
                echo "$me: src/$h includes \"$d\", which is not in src/" >&2
                exit 1
            fi
            case "$emitted" in
            *" $d "*) ;;
            *) ready=0 ;;
            esac
        done
        if [ "$ready" -eq 1 ]; then
            order="$order $h"
            emitted="$emitted$h "
            progress=1
        else
            left="$left $h"
        fi
    done
    if [ "$progress" -eq 0 ]; then
        echo "$me: #include cycle among:$left" >&2
        exit 1
    fi
    remaining=$left
done

# ---- 2. sources: library alphabetically, main.c last
sources=""
for f in src/*.c; do
    if [ -f "$f" ] && [ "$f" != src/main.c ]; then
        sources="$sources $f"
    fi
done
if [ -f src/main.c ]; then
    sources="$sources src/main.c"
fi

for c in $sources; do
    for d in $(local_includes "$c"); do
        if [ ! -f "src/$d" ]; then
            echo "$me: $c includes \"$d\", which is not in src/" >&2
            exit 1
        fi
    done
done

# ---- 3. warn about file-scope names defined in more than one .c file
if [ -n "$sources" ]; then
    # shellcheck disable=SC2086
    awk -v me="$me" '
    function note(kind, name) {
        if (name == "" || name in keyword) return
        key = kind " " name
        if (index(" " files[key] " ", " " FILENAME " ") == 0) {
            files[key] = files[key] (files[key] == "" ? "" : " ") FILENAME
            count[key]++
        }
    }
    BEGIN {
        n = split("void char short int long float double signed unsigned const " \
                  "volatile struct union enum inline real vec3 size_t", kw, " ")
        for (i = 1; i <= n; i++) keyword[kw[i]] = 1
    }
    /^(static|MCPM_INLINE)[ \t]/ {
        line = $0
        if (match(line, /[(\[=;]/)) line = substr(line, 1, RSTART - 1)
        sub(/[ \t]+$/, "", line)
        if (match(line, /[A-Za-z_][A-Za-z0-9_]*$/)) note("static", substr(line, RSTART))
    }
    /^(struct|union|enum)[ \t]+[A-Za-z_][A-Za-z0-9_]*[ \t]*\{/ {
        split($0, w, /[ \t{]+/)
        note(w[1], w[2])
    }
    /^typedef[ \t]/ {
        line = $0
        if (match(line, /;/)) {
            line = substr(line, 1, RSTART - 1)
            if (match(line, /[A-Za-z_][A-Za-z0-9_]*$/)) note("typedef", substr(line, RSTART))
        }
    }
    END {
        for (key in count)
            if (count[key] > 1)
                printf "%s: warning: %s defined in several files: %s (keep file-scope names unique)\n", \
                       me, key, files[key] > "/dev/stderr"
    }' $sources
fi

# ---- 4. print
header_macros=$(for h in $order; do defined_macros "src/$h"; done | LC_ALL=C sort -u)

cat <<'EOF'
/* mcpm-onefile.c -- the whole of mcpm in one file, generated by
 * tools/ports/onefile.sh from src/ (do not edit; edit src/ and regenerate).
 * Build, e.g.:  cc -std=c99 -O2 mcpm-onefile.c -o mcpm -lm -pthread
 *         or:   cc -std=c99 -O2 -DMCPM_NO_THREADS mcpm-onefile.c -o mcpm -lm
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
EOF

# The headers' MCPM_INLINE helpers now sit in the main file, where clang's
# -Wunused-function would flag the ones a build never calls; silence that
# for the header section only (the .c files' statics stay checked).
cat <<'EOF'
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wunused-function"
#endif
EOF

for h in $order; do
    emit "src/$h"
done

cat <<'EOF'

#if defined(__clang__)
#pragma clang diagnostic pop
#endif
EOF

for c in $sources; do
    emit "$c"
    own=$(defined_macros "$c")
    for m in $own; do
        case "
$header_macros
" in
        *"
$m
"*) ;;
        *) printf '#undef %s\n' "$m" ;;
        esac
    done
done
