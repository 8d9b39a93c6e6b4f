/* materials.c -- see materials.h.
 *
 * The readers leave each material its origin (scene_material.at) and a
 * list of notes in the scene (struct scene_note, in the order made); the
 * table sorts the notes once by (material, file, line, order made), so
 * each material's notes follow it in file order whatever the order they
 * were found in (a kind's unused statements are known only at the end of
 * its block).
 */
#include <stdlib.h>
#include <string.h>

#include "materials.h"

static int from_obj(const struct scene *s, const struct scene_material *m)
{
    const char *f = scene_file_name(s, m->at.file);
    size_t n = strlen(f);
    return m->replaceable && n >= 4 &&
           (strcmp(f + n - 4, ".obj") == 0 || strcmp(f + n - 4, ".OBJ") == 0);
}

static int note_is(const struct scene_note *n, const char *what)
{
    return n->mat >= 0 && strncmp(n->text, what, strlen(what)) == 0;
}

/* Triangles and spheres of each material (caller frees), or NULL. */
static int *uses(const struct scene *s)
{
    int *u = (int *)calloc((size_t)(s->nmats > 0 ? s->nmats : 1) * 2, sizeof *u), i;
    if (!u)
        return NULL;
    for (i = 0; i < s->ntris; i++)
        u[2 * s->tris[i].mat]++;
    for (i = 0; i < s->nspheres; i++)
        u[2 * s->spheres[i].mat + 1]++;
    return u;
}

void materials_count(const struct scene *s, struct materials_counts *c)
{
    int *u = uses(s), i, k;
    memset(c, 0, sizeof *c);
    c->n = s->nmats;
    for (i = 0; i < s->nmats; i++) {
        const struct scene_material *m = &s->mats[i];
        int changed = 0;
        c->from_mtl += m->replaceable && !from_obj(s, m);
        c->from_scene += !m->replaceable;
        c->dflt += from_obj(s, m);
        c->emissive += !v3_is_zero(m->emission);
        c->unused += u && u[2 * i] + u[2 * i + 1] == 0;
        for (k = 0; k < s->nnotes; k++)
            if (s->notes[k].mat == i)
                changed |= note_is(&s->notes[k], "changed:");
        c->changed += changed;
    }
    for (k = 0; k < s->nnotes; k++) {
        c->replaced += note_is(&s->notes[k], "replaced:") || note_is(&s->notes[k], "not used:");
        c->ignored += note_is(&s->notes[k], "ignored:");
    }
    free(u);
}

/* A note's place in the table: by material, file, line, then the order
 * made. */
struct note_key {
    int mat, file, line, at;
};

static int note_cmp(const void *a, const void *b)
{
    const struct note_key *x = (const struct note_key *)a, *y = (const struct note_key *)b;
    if (x->mat != y->mat)
        return x->mat < y->mat ? -1 : 1;
    if (x->file != y->file)
        return x->file < y->file ? -1 : 1;
    if (x->line != y->line)
        return x->line < y->line ? -1 : 1;
    return (x->at > y->at) - (x->at < y->at);
}

/* What m became, as the scene line that makes it (without the name). */
static void write_kind(const struct scene_material *m, FILE *f)
{
    vec3 c = m->color, e = m->emission;
    int emits = !v3_is_zero(e);
    if (m->kind == MAT_DIFFUSE && emits && v3_is_zero(c))
        fprintf(f, "emissive %g %g %g", (double)e.x, (double)e.y, (double)e.z);
    else if (m->kind == MAT_GLASS)
        fprintf(f, "glass %g %g %g %g", (double)m->ior, (double)c.x, (double)c.y, (double)c.z);
    else
        fprintf(f, "%s %g %g %g", m->kind == MAT_MIRROR ? "mirror" : "diffuse", (double)c.x,
                (double)c.y, (double)c.z);
    if (emits && !(m->kind == MAT_DIFFUSE && v3_is_zero(c)))
        fprintf(f, " emit %g %g %g", (double)e.x, (double)e.y, (double)e.z);
    if (m->two_sided)
        fputs(" twosided", f);
}

static void write_uses(const int *u, FILE *f)
{
    if (u[0] + u[1] == 0)
        fputs("  # unused", f);
    else if (u[1] == 0)
        fprintf(f, "  # %d triangle%s", u[0], u[0] == 1 ? "" : "s");
    else if (u[0] == 0)
        fprintf(f, "  # %d sphere%s", u[1], u[1] == 1 ? "" : "s");
    else
        fprintf(f, "  # %d triangle%s, %d sphere%s", u[0], u[0] == 1 ? "" : "s", u[1],
                u[1] == 1 ? "" : "s");
}

static void write_at(const struct scene *s, struct scene_origin at, FILE *f)
{
    if (at.file >= 0)
        fprintf(f, "%s:%d: ", scene_file_name(s, at.file), at.line);
    else
        fputs("(built in code): ", f);
}

int materials_write(const struct scene *s, const char *name, FILE *f)
{
    struct note_key *keys = (struct note_key *)malloc((size_t)(s->nnotes + 1) * sizeof *keys);
    int *u = uses(s), i, k, n = 0;
    if (!keys || !u) {
        free(keys);
        free(u);
        return -1;
    }
    for (k = 0; k < s->nnotes; k++)
        if (s->notes[k].mat >= 0) {
            keys[n].mat = s->notes[k].mat;
            keys[n].file = s->notes[k].at.file;
            keys[n].line = s->notes[k].at.line;
            keys[n++].at = k;
        }
    qsort(keys, (size_t)n, sizeof *keys, note_cmp);
    fprintf(f, "# %d material%s of %s: where each is defined, what it became (a scene line that "
               "makes it), what of it was ignored or changed\n",
            s->nmats, s->nmats == 1 ? "" : "s", name);
    for (i = 0, k = 0; i < s->nmats; i++) {
        write_at(s, s->mats[i].at, f);
        fprintf(f, "material %s ", s->mats[i].name);
        write_kind(&s->mats[i], f);
        write_uses(u + 2 * i, f);
        fputc('\n', f);
        for (; k < n && keys[k].mat == i; k++) {
            write_at(s, s->notes[keys[k].at].at, f);
            fprintf(f, "  %s\n", s->notes[keys[k].at].text);
        }
    }
    free(keys);
    free(u);
    return ferror(f) ? -1 : 0;
}
