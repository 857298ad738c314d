/* Per-edge set-up of the intrinsic feature interpolation (twin of the numpy path of
 * interpolate.intrinsic.FeatureInterpolator).
 *
 * Three passes (edges, turning vectors, blend), with two numpy calls between
 * them: the edge lengths are numpy's np.abs of the edges and the turning
 * angles numpy's np.arctan2 of the turning vectors.
 * numpy computes both with CPU-dependent SIMD code (a fused multiply-add in its
 * complex abs, SVML's atan2 on AVX-512), which libm's hypot and atan2 do not
 * reproduce bit for bit.  Everything else is plain double arithmetic in the
 * numpy path's order, so the results are identical.
 *
 * Flat edge axis: edge e of shape s starts at vertex (a0 + e) % n (closed) or
 * e (open); feature f owns edges [starts[f], starts[f + 1]).  Arrays of both
 * shapes are stacked, shape P first.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "kernels.h"

#define PAIRWISE_BLOCK 128 /* numpy's PW_BLOCKSIZE */

/* The hottest elementwise loops run in blocks of BLOCK plus a remainder: GCC's
 * -O2 vectorises a loop of fixed length but not one that needs a remainder
 * loop.  Elementwise, vectorising changes no result. */
#define BLOCK 4

static const double PI = 3.14159265358979323846;

/* The sums and products match numpy's only if each one is rounded to double. */
static int exact_doubles(void) {
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
    return 0;
#else
    return 1;
#endif
}

/* numpy's pairwise summation (DOUBLE_pairwise_sum). */
static double pairwise_sum(const double *a, int64_t n) {
    if (n < 8) {
        double res = 0.0;
        for (int64_t i = 0; i < n; ++i) res += a[i];
        return res;
    }
    if (n <= PAIRWISE_BLOCK) {
        double r[8];
        int64_t i;
        for (int j = 0; j < 8; ++j) r[j] = a[j];
        for (i = 8; i < n - (n % 8); i += 8)
            for (int j = 0; j < 8; ++j) r[j] += a[i + j];
        double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) res += a[i];
        return res;
    }
    int64_t n2 = n / 2;
    n2 -= n2 % 8;
    return pairwise_sum(a, n2) + pairwise_sum(a + n2, n - n2);
}

/* np.add.reduceat over one segment: its first element plus the pairwise sum of the rest. */
static double segment_sum(const double *a, int64_t count) {
    return count > 1 ? a[0] + pairwise_sum(a + 1, count - 1) : a[0];
}

/* np.maximum: NaN propagates. */
static double nan_max(double a, double b) { return (a >= b || a != a) ? a : b; }

/* np.mod(a, b) (npy_remainder): fmod moved to the sign of the divisor. */
static double remainder_floor(double a, double b) {
    double mod = fmod(a, b);
    if (b == 0.0) return mod;
    if (mod != 0.0) {
        if ((b < 0.0) != (mod < 0.0)) mod += b;
    } else {
        mod = copysign(0.0, b);
    }
    return mod;
}

/* _wrap: angle to [-pi, pi). */
static double wrap_angle(double x) { return remainder_floor(x + PI, 2.0 * PI) - PI; }

/* out[m] = z[m + 2] - z[m]: the edge vectors of a run of consecutive vertices. */
static void edge_run(const double *restrict z, double *restrict out, int64_t n_edges) {
    int64_t m = 0;
    for (; m + BLOCK <= 2 * n_edges; m += BLOCK)
        for (int j = 0; j < BLOCK; ++j) out[m + j] = z[m + j + 2] - z[m + j];
    for (; m < 2 * n_edges; ++m) out[m] = z[m + 2] - z[m];
}

/* Edge vectors of both shapes, (2, E, 2): P's, then Q's, for numpy's np.abs.
 * Returns 0, or 1 where the platform's arithmetic cannot match numpy's (the
 * caller then takes the numpy path). */
SM_EXPORT int64_t sm_intrinsic_edges(const double *p, const double *q, int64_t n, int64_t a0, int32_t closed,
                                     double *edges) {
    if (!exact_doubles() || n < 2 || a0 < 0 || a0 >= n || (!closed && a0 != 0)) return 1;
    const int64_t n_edges = closed ? n : n - 1;
    for (int s = 0; s < 2; ++s) {
        const double *z = s ? q : p;
        double *e = edges + 2 * n_edges * s;
        if (!closed) {
            edge_run(z, e, n_edges);
            continue;
        }
        /* Edges from vertices a0 .. n - 2, the closing one n - 1 -> 0, then 0 .. a0 - 1. */
        edge_run(z + 2 * a0, e, n - 1 - a0);
        double *wrap = e + 2 * (n - 1 - a0);
        wrap[0] = z[0] - z[2 * (n - 1)];
        wrap[1] = z[1] - z[2 * (n - 1) + 1];
        edge_run(z, wrap + 2, a0);
    }
    return 0;
}

/* Check that the starts partition the edge axis into non-empty features. */
static int bad_starts(const int64_t *starts, int64_t n_edges, int64_t n_feat) {
    if (n_feat < 1 || starts[0] != 0 || starts[n_feat - 1] >= n_edges) return 1;
    for (int64_t f = 1; f < n_feat; ++f)
        if (starts[f] <= starts[f - 1]) return 1;
    return 0;
}

/* The maximum (np.max, NaN propagating): it does not depend on the order, so
 * four running maxima. */
static double max_of(const double *a, int64_t count) {
    double m[4] = {a[0], a[0], a[0], a[0]};
    int64_t i = 0;
    for (; i + 4 <= count; i += 4)
        for (int j = 0; j < 4; ++j) m[j] = nan_max(m[j], a[i + j]);
    for (; i < count; ++i) m[0] = nan_max(m[0], a[i]);
    return nan_max(nan_max(m[0], m[1]), nan_max(m[2], m[3]));
}

/* _edge_scale: the power of two that brings the longest edge into [0.5, 1). */
static double edge_scale(const double *len, int64_t n_edges) {
    const double m = max_of(len, n_edges);
    if (!(m > 0.0) || !isfinite(m)) return 1.0; /* np.frexp gives the exponent 0 */
    int e;
    frexp(m, &e);
    return ldexp(1.0, -e);
}

/* Scaled edge vectors of a run of consecutive vertices; returns how many are zero
 * edges (length <= tol), counted in a double so that the loop vectorises. */
static double run_vectors(const double *restrict z, const double *restrict len, int64_t count, double scale,
                          double tol, double *restrict vx, double *restrict vy) {
    double zeros[BLOCK] = {0.0};
    int64_t i = 0;
    for (; i + BLOCK <= count; i += BLOCK)
        for (int j = 0; j < BLOCK; ++j) {
            vx[i + j] = (z[2 * (i + j) + 2] - z[2 * (i + j)]) * scale;
            vy[i + j] = (z[2 * (i + j) + 3] - z[2 * (i + j) + 1]) * scale;
            zeros[j] += len[i + j] > tol ? 0.0 : 1.0;
        }
    for (; i < count; ++i) {
        vx[i] = (z[2 * i + 2] - z[2 * i]) * scale;
        vy[i] = (z[2 * i + 3] - z[2 * i + 1]) * scale;
        zeros[0] += len[i] > tol ? 0.0 : 1.0;
    }
    return (zeros[0] + zeros[1]) + (zeros[2] + zeros[3]);
}

/* One feature's scaled edge vectors (_edge_angles); its first edge starts at
 * vertex j0 of the n-vertex contour z.  A zero edge repeats the previous
 * non-zero edge of the feature, or else its first one, or else the axis. */
static void feature_vectors(const double *z, int64_t n, int64_t j0, const double *len, int64_t count, double scale,
                            double tol, double ax, double ay, double *vx, double *vy) {
    const int64_t head = n - 1 - j0; /* edges before the closing one n - 1 -> 0 */
    double zeros;
    if (head >= count) {
        zeros = run_vectors(z + 2 * j0, len, count, scale, tol, vx, vy);
    } else {
        zeros = run_vectors(z + 2 * j0, len, head, scale, tol, vx, vy);
        vx[head] = (z[0] - z[2 * (n - 1)]) * scale;
        vy[head] = (z[1] - z[2 * (n - 1) + 1]) * scale;
        zeros += len[head] > tol ? 0.0 : 1.0;
        zeros += run_vectors(z, len + head + 1, count - head - 1, scale, tol, vx + head + 1, vy + head + 1);
    }
    if (zeros == 0.0) return; /* the usual case */
    int64_t first = 0;
    while (first < count && !(len[first] > tol)) ++first;
    const double fx = first < count ? vx[first] : ax, fy = first < count ? vy[first] : ay;
    for (int64_t i = 0; i < first; ++i) {
        vx[i] = fx;
        vy[i] = fy;
    }
    for (int64_t i = first + 1; i < count; ++i)
        if (!(len[i] > tol)) {
            vx[i] = vx[i - 1];
            vy[i] = vy[i - 1];
        }
}

/* Turning vectors v_i * conj(v_{i-1}) in place of the edge vectors, backwards so
 * that v_{i-1} is still there; the first one is v_0 * conj(axis). */
static void turn_vectors(double *restrict vx, double *restrict vy, int64_t count, double ax, double ay) {
    int64_t hi = count; /* elements hi .. count - 1 are done */
    for (; hi - BLOCK >= 1; hi -= BLOCK)
        for (int j = 1; j <= BLOCK; ++j) {
            const int64_t i = hi - j;
            const double x = vx[i], y = vy[i], px = vx[i - 1], py = vy[i - 1];
            vx[i] = x * px + y * py;
            vy[i] = y * px - x * py;
        }
    for (int64_t i = hi - 1; i > 0; --i) {
        const double x = vx[i], y = vy[i], px = vx[i - 1], py = vy[i - 1];
        vx[i] = x * px + y * py;
        vy[i] = y * px - x * py;
    }
    const double x = vx[0], y = vy[0];
    vx[0] = x * ax + y * ay;
    vy[0] = y * ax - x * ay;
}

/* Turning vectors of both shapes, whose np.arctan2 are the turning angles.
 *
 * p, q (n, 2): the contours; a0: the first anchor (0 if open).
 * block (8, E): rows 0 and 1 hold the lengths L1, L2; rows 2-3 receive the
 *     y and rows 4-5 the x components of the turning vectors of P and Q (at
 *     a feature's first edge: the edge in the feature's frame, whose angle
 *     starts the sum).
 * axes (2, F, 2): each feature's unit x axis in P and Q.
 * arcs (2, F): each feature's arc length in P and Q.
 * Returns 0, or 1 if the arguments are inconsistent. */
SM_EXPORT int64_t sm_intrinsic_turns(const double *p, const double *q, int64_t n, int64_t a0, int32_t closed,
                                     double *block, const double *axes, const double *arcs, const int64_t *starts,
                                     int64_t n_edges, int64_t n_feat) {
    if (n_edges != (closed ? n : n - 1) || a0 < 0 || a0 >= n || (!closed && a0 != 0) ||
        bad_starts(starts, n_edges, n_feat))
        return 1;
    for (int s = 0; s < 2; ++s) {
        const double *len = block + s * n_edges, scale = edge_scale(len, n_edges);
        for (int64_t f = 0; f < n_feat; ++f) {
            const int64_t e0 = starts[f], count = (f + 1 < n_feat ? starts[f + 1] : n_edges) - e0;
            const int64_t sf = s * n_feat + f;
            const double tol = 1e-12 * (arcs[sf] / (double)count), ax = axes[2 * sf], ay = axes[2 * sf + 1];
            double *vy = block + (2 + s) * n_edges + e0, *vx = block + (4 + s) * n_edges + e0;
            feature_vectors(s ? q : p, n, (a0 + e0) % n, len + e0, count, scale, tol, ax, ay, vx, vy);
            turn_vectors(vx, vy, count, ax, ay);
        }
    }
    return 0;
}

/* out = (a + b) / 2; returns max |a - b| (np.maximum.reduceat: the maximum does not
 * depend on the order, so four running maxima). */
static double half_sums(const double *restrict a, const double *restrict b, int64_t count, double *restrict out) {
    double m[4] = {fabs(a[0] - b[0]), fabs(a[0] - b[0]), fabs(a[0] - b[0]), fabs(a[0] - b[0])};
    int64_t i = 0;
    for (; i + 4 <= count; i += 4)
        for (int j = 0; j < 4; ++j) m[j] = nan_max(m[j], fabs(a[i + j] - b[i + j]));
    for (; i < count; ++i) m[0] = nan_max(m[0], fabs(a[i] - b[i]));
    for (i = 0; i + BLOCK <= count; i += BLOCK)
        for (int j = 0; j < BLOCK; ++j) out[i + j] = 0.5 * (a[i + j] + b[i + j]);
    for (; i < count; ++i) out[i] = 0.5 * (a[i] + b[i]);
    return nan_max(nan_max(m[0], m[1]), nan_max(m[2], m[3]));
}

/* out = a / d, elementwise. */
static void quotients(const double *restrict a, double d, int64_t count, double *restrict out) {
    int64_t i = 0;
    for (; i + BLOCK <= count; i += BLOCK)
        for (int j = 0; j < BLOCK; ++j) out[i + j] = a[i + j] / d;
    for (; i < count; ++i) out[i] = a[i] / d;
}

/* One feature's tweak weights, arc shares (by index where an arc is zero) and
 * length changes; ``l2_dl`` holds L2 on entry and L2 - L1 on return. */
static void feature_lengths(const double *restrict L1, double *l2_dl, int64_t count, double l_tol, double arc1,
                            double arc2, double *restrict w, double *restrict inc1, double *restrict dinc) {
    const double by_count = 1.0 / (double)count;
    if (arc1 > 0.0)
        quotients(L1, arc1, count, inc1);
    else
        for (int64_t i = 0; i < count; ++i) inc1[i] = by_count;
    if (arc2 > 0.0)
        quotients(l2_dl, arc2, count, dinc);
    else
        for (int64_t i = 0; i < count; ++i) dinc[i] = by_count;
    int64_t i = 0;
    for (; i + BLOCK <= count; i += BLOCK)
        for (int j = 0; j < BLOCK; ++j) {
            const double a = L1[i + j], b = l2_dl[i + j], m = nan_max(fabs(a - b), l_tol);
            w[i + j] = m * m;
            dinc[i + j] -= inc1[i + j];
            l2_dl[i + j] = b - a;
        }
    for (; i < count; ++i) {
        const double a = L1[i], b = l2_dl[i], m = nan_max(fabs(a - b), l_tol);
        w[i] = m * m;
        dinc[i] -= inc1[i];
        l2_dl[i] = b - a;
    }
}

/* An int64 into a slot of a float64 row. */
static void store_index(double *slot, int64_t value) { memcpy(slot, &value, sizeof value); }

/* All per-edge arrays but L1 (_edge_arrays), from the lengths and turning angles.
 *
 * block (8, E): rows 0 and 1 hold L1 and L2, rows 6 and 7 the turning angles
 *     of P and Q (at a feature's first edge: its absolute angle).  On return
 *     rows 1-6 hold L2 - L1, the tweak weights, inc1, inc2 - inc1, beta1 and
 *     dbeta, and row 7 (as int64) the feature of every edge.
 * arcs (2, F): each feature's arc length in P and Q.
 * Returns 0, or 1 if the starts do not partition the edge axis. */
SM_EXPORT int64_t sm_intrinsic_blend(double *block, const double *arcs, const int64_t *starts, int64_t n_edges,
                                     int64_t n_feat) {
    if (bad_starts(starts, n_edges, n_feat)) return 1;
    const double *L1 = block, *L2 = block + n_edges;
    double *dL = block + n_edges, *w = block + 2 * n_edges, *inc1 = block + 3 * n_edges;
    double *dinc = block + 4 * n_edges, *beta1 = block + 5 * n_edges, *dbeta = block + 6 * n_edges;
    const double *turn1 = block + 6 * n_edges, *turn2 = block + 7 * n_edges;
    double *seg = block + 7 * n_edges; /* int64 slots, written with memcpy (no aliasing through types) */
    double cs1 = 0.0, cs2 = 0.0;
    for (int64_t f = 0; f < n_feat; ++f) {
        const int64_t e0 = starts[f], e1 = f + 1 < n_feat ? starts[f + 1] : n_edges, count = e1 - e0;
        /* Running sums per feature (_segment_cumsum): a global np.cumsum (the first
         * element as is, then one addition after another) minus its value before
         * the feature.  Each element is read before its slot is rewritten. */
        const double t1 = turn1[e0], t2 = turn2[e0];
        cs1 = f ? cs1 + t1 : t1;
        cs2 = f ? cs2 + t2 : t2;
        const double base1 = cs1 - t1, base2 = cs2 - t2;
        const double alpha1 = cs1 - base1, alpha2 = cs2 - base2;
        /* First-edge angle by shortest difference, the turning angles unwrapped. */
        const double shift = (wrap_angle(alpha2 - alpha1) - alpha2) + alpha1;
        beta1[e0] = alpha1;
        dbeta[e0] = (shift + alpha2) - alpha1;
        store_index(seg + e0, f);
        for (int64_t i = e0 + 1; i < e1; ++i) {
            cs1 += turn1[i];
            cs2 += turn2[i];
            const double b1 = cs1 - base1, b2 = cs2 - base2;
            beta1[i] = b1;
            dbeta[i] = (shift + b2) - b1;
            store_index(seg + i, f);
        }
        /* Tweak weights (_tweak_weights); the weight row first holds the mean lengths. */
        const double max_diff = half_sums(L1 + e0, L2 + e0, count, w + e0);
        const double mean_len = segment_sum(w + e0, count) / (double)count;
        const double l_tol = nan_max(1e-4 * max_diff, 1e-6 * mean_len);
        feature_lengths(L1 + e0, dL + e0, count, l_tol, arcs[f], arcs[n_feat + f], w + e0, inc1 + e0, dinc + e0);
    }
    return 0;
}
