/* kd.h -- the photon kd-tree: a balanced median-split tree for radius queries.
 *
 * What it does: indexes one photon pass's points (or any points) so that the
 * SPPM gather can ask "which points lie within radius r of p?" in about
 * O(log n + k) instead of O(n).  It is a balanced kd-tree after
 * [Jensen 2001, §6.3]: every interior node stores the median point along the
 * axis of largest extent of its points' bounding box, so the depth is at
 * most floor(log2 n) + 1 whatever the distribution (duplicates, planes,
 * lines, a single repeated point).  Small subtrees are leaf buckets scanned
 * linearly, which is faster than descending to single points.  Build is a
 * median selection per node (three-way quickselect with a heapsort
 * fallback), expected O(n log n) [Wald & Havran 2006 discuss the trade-offs];
 * kd_build_pool runs it on a worker pool and gives the very tree kd_build
 * gives, whatever the number of threads (kd_build.c says how).
 *
 * Layout (implicit, no node structs, no per-node allocation): a subtree is a
 * slot range [lo, hi) of the arrays below; the whole tree is [0, n).  A range
 * with more than KD_LEAF_SIZE slots is an interior node whose point sits in
 * slot m = lo + (hi - lo) / 2, split on axis[m] (0, 1, 2 = x, y, z); its left
 * child is [lo, m), its right child [m + 1, hi).  Invariant: every point in
 * the left child has coordinate <= pos[m] on that axis, every point in the
 * right child >= (equal values may go either side).  A range of at most
 * KD_LEAF_SIZE slots is a leaf bucket and each of its slots has
 * axis = KD_AXIS_LEAF.  kd_validate() checks all of this.
 *
 * Exactness: a point is reported iff kd_dist2(pts[i], p) <= r2, the very
 * expression a brute-force loop would evaluate, so results match a brute
 * force bit for bit (including d2 == r2 and r2 == 0).  A subtree is skipped
 * only when a lower bound on its distance exceeds r2: the sum, in kd_dist2's
 * x, y, z order, of squared rounded gaps from p to the planes bounding it.
 * Rounding is monotone and every term is >= 0, so each gap term is <= the
 * matching term of any point inside and the sum is <= that point's computed
 * kd_dist2: a skipped point can never have had d2 <= r2.  (Assumes IEEE
 * arithmetic without excess precision, FLT_EVAL_METHOD == 0, and no FMA
 * contraction: the Makefile builds with -ffp-contract=off.)
 *
 * Owns: the arrays of struct kd (freed by kd_free).  kd_build reuses them
 * when they are large enough, so rebuilding every pass does not allocate.
 * Trees of many points also keep the parallel build's scratch (a second
 * copy of pos and index, per-chunk counts).
 *
 * Thread-safety: kd_build, kd_build_pool and kd_free need exclusive access;
 * any number of threads may call kd_query / kd_query_slots / kd_count /
 * kd_query_stats on one built tree concurrently (they only read it and keep
 * their stack locally).
 */
#ifndef MCPM_KD_H
#define MCPM_KD_H

#include <stddef.h>

#include "err.h"
#include "sched.h"
#include "vec.h"

#define KD_LEAF_SIZE 6 /* ranges of at most this many slots are leaf buckets */
#define KD_AXIS_LEAF 3 /* axis[] value of a slot inside a leaf bucket */

struct kd {
    int n;               /* number of points */
    int *index;          /* permutation: tree slot -> input point index */
    vec3 *pos;           /* positions in tree order (copy of the input) */
    unsigned char *axis; /* split axis of the node whose point is in this slot, or KD_AXIS_LEAF */
    int cap;             /* slots allocated in each array (>= n) */
    vec3 lo, hi;         /* bounding box of all points (valid when n > 0) */
    /* the parallel build's scratch (kd_build.c), NULL until a tree needs it */
    vec3 *spos;
    int *sidx;
    struct kd_chunk *chunk;
    size_t scratch_bytes;
};

/* Work counters of one query, for complexity checks and tuning. */
struct kd_stats {
    int nodes;  /* interior nodes entered */
    int leaves; /* leaf buckets scanned */
    int tested; /* points whose distance was computed */
    int found;  /* points within the radius */
};

/* The squared distance the tree uses, (a - b).(a - b) summed x, y, z in this
 * order in `real`.  A brute-force oracle must use this to agree exactly. */
MCPM_INLINE real kd_dist2(vec3 a, vec3 b)
{
    real dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return dx * dx + dy * dy + dz * dz;
}

/* Make an empty tree that owns nothing (safe to query, build, free). */
void kd_init(struct kd *t);

/* (Re)build over pts[0..n-1] (copied; pts is not kept).  n = 0 is valid.
 * Memory is reused when n <= t->cap and grows with a little slack
 * otherwise, so passes of similar size never reallocate.  Fails (returns -1,
 * fills e) when n < 0, pts is NULL with n > 0, a coordinate is not finite, or
 * memory runs out; the tree is then empty (n = 0) but still valid. */
int kd_build(struct kd *t, const vec3 *pts, int n, struct err *e);

/* kd_build with its passes spread over pool's workers (NULL: on the
 * caller).  The tree is the same bit for bit for every pool size and the
 * same as kd_build's.  Must not be called from inside a pool job. */
int kd_build_pool(struct kd *t, const vec3 *pts, int n, struct sched *pool, struct err *e);

/* Release the arrays; the tree is empty again (as after kd_init). */
void kd_free(struct kd *t);

/* Call fn(ctx, i, d2) once for every input point i with
 * d2 = kd_dist2(pts[i], p) <= r2 (inclusive).  Order unspecified.  A
 * negative or NaN r2 finds nothing.  Thread-safe for concurrent queries. */
typedef void (*kd_visit_fn)(void *ctx, int i, real d2);
void kd_query(const struct kd *t, vec3 p, real r2, kd_visit_fn fn, void *ctx);

/* kd_query, but fn gets each point's tree slot s instead of its input
 * index (that is t->index[s]), in the same order: a caller that keeps its
 * per-point data in slot order reads it where the query reads the tree. */
void kd_query_slots(const struct kd *t, vec3 p, real r2, kd_visit_fn fn, void *ctx);

/* The slots s whose point q has squared distance <= r2 to the box [a, b]
 * (per axis the rounded gap, squared, summed x, y, z), into slots[] in a
 * fixed order; returns their number, or -1 (and stops) once there are more
 * than max.  Every point within r2 of a point of the box is among them. */
int kd_query_box(const struct kd *t, vec3 a, vec3 b, real r2, int max, int *slots);

/* Number of points kd_query would visit. */
int kd_count(const struct kd *t, vec3 p, real r2);

/* kd_count that also fills *work (if non-NULL) with the work done. */
int kd_query_stats(const struct kd *t, vec3 p, real r2, struct kd_stats *work);

/* Heap bytes owned by the tree (what the arrays hold, not just n). */
size_t kd_memory_bytes(const struct kd *t);

/* Check the layout invariants above (permutation, axis tags, split order,
 * bounding box).  O(n log n).  Returns 0, or -1 with the first violation in
 * e.  For tests and debugging. */
int kd_validate(const struct kd *t, struct err *e);

#endif
