/* Moments of every feature pair for similarity._similarity_table (twin of
 * its numpy path: the same results to rounding).
 *
 * A feature is a polyline between two vertices of a contour, on its own
 * chord parameter t in [0, 1], centred on its mean.  Only
 * S_zw = int conj(z) w dt couples a pair.  Integrated by parts twice,
 *
 *     int conj(z) w dt = conj(z(1)) W(1) + sum_k conj(kappa_k) WW(t_k)
 *
 * over the knots t_k of z after the first (the end included), kappa_k the
 * jump of dz/dt there, W = int w and WW = int W.  WW is a cubic on each
 * segment of w, so a pair costs one cubic per knot of z, its segment found
 * through a bucket table over t instead of a merge of both knot lists.  The
 * jumps of dz/dt are the feature's length times the jumps of the contour's
 * unit tangent, one array for all features.  Pairs that fit almost exactly
 * get E_min from the residual integrated on the merged knots of both
 * features, which does not lose digits to cancellation as
 * S_ww - |S_zw|^2 / S_zz does.
 *
 * Memory is linear in the contours and in the longest feature.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"

#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#include <emmintrin.h>
#define SM_SSE2 1
#endif

/* Buckets per segment in a feature's lookup table: with two, the scan from a
 * bucket's start almost never passes more than two knots. */
#define BUCKETS_PER_SEGMENT 2
/* Longest feature (segments) the int32 bucket tables can index. */
#define MAX_SEGMENTS ((int64_t)1 << 29)
#define ONE_SIXTH (1.0 / 6.0)

typedef struct {
    const double *pts; /* (n, 2) */
    int64_t n;
    double cx, cy; /* centroid: coordinates are taken relative to it */
    double *edge;  /* (n) |z[v + 1] - z[v]|, cyclic; 0 after the last vertex of an open contour */
    double *turn;  /* (2n) jump of the unit tangent at each vertex, or NULL */
} contour;

typedef struct {
    int64_t v0, n_seg; /* first vertex and number of segments */
    int point;         /* one vertex: a constant on [0, 1] */
    double length, inv_length;
    double mx, my;   /* mean, the centre of the feature's coordinates */
    double mux, muy; /* mean of the centred feature (~0, kept for exactness) */
    double s_zz;     /* second central moment */
    double ex, ey;   /* last knot, centred */
    double tx, ty;   /* unit tangent of the last segment */
} span;

typedef struct {
    double *t;       /* (n_seg + 3) knots, then +inf twice to end every scan */
    double *z;       /* (2 (n_seg + 1)) centred knots */
    double *poly;    /* (8 (n_seg + 1)) WW, W, z / 2, dz/dt / 6 at each knot, re/im */
    int32_t *bucket; /* (n_b + 2) knot where each bucket's scan starts, then a spare */
    int64_t n_b;
    int64_t crowd; /* most knots a scan from a bucket's start can pass */
} table;

static void unit_tangent(const contour *c, int64_t v, double *ux, double *uy) {
    const int64_t w = v + 1 == c->n ? 0 : v + 1;
    const double e = c->edge[v];
    if (e > 0.0) {
        const double inv = 1.0 / e;
        *ux = ((c->pts[2 * w] - c->cx) - (c->pts[2 * v] - c->cx)) * inv;
        *uy = ((c->pts[2 * w + 1] - c->cy) - (c->pts[2 * v + 1] - c->cy)) * inv;
    } else {
        *ux = *uy = 0.0;
    }
}

/* Centroid, edge lengths and (if c->turn) tangent jumps.  Returns 0, or 1 if
 * a coordinate or an edge length is not finite. */
static int contour_arrays(contour *c, int closed) {
    const int64_t n = c->n;
    const double *p = c->pts;
    double sx = 0.0, sy = 0.0;
    for (int64_t v = 0; v < n; ++v) {
        sx += p[2 * v];
        sy += p[2 * v + 1];
    }
    if (!(fabs(sx) <= DBL_MAX && fabs(sy) <= DBL_MAX)) return 1;
    c->cx = sx / (double)n;
    c->cy = sy / (double)n;
    for (int64_t v = 0; v < n; ++v) {
        const int64_t w = v + 1 == n ? 0 : v + 1;
        if (!closed && w == 0) {
            c->edge[v] = 0.0;
            continue;
        }
        const double dx = (p[2 * w] - c->cx) - (p[2 * v] - c->cx);
        const double dy = (p[2 * w + 1] - c->cy) - (p[2 * v + 1] - c->cy);
        const double sq = dx * dx + dy * dy;
        /* hypot's value to an ulp, at a fraction of its cost, unless the
         * squares overflow or underflow. */
        c->edge[v] = (sq > 1e-290 && sq < 1e290) ? sqrt(sq) : hypot(dx, dy);
        if (!(c->edge[v] <= DBL_MAX)) return 1;
    }
    if (c->turn == NULL) return 0;
    double px = 0.0, py = 0.0;
    if (closed) unit_tangent(c, n - 1, &px, &py);
    for (int64_t v = 0; v < n; ++v) {
        double ux, uy;
        unit_tangent(c, v, &ux, &uy);
        c->turn[2 * v] = ux - px;
        c->turn[2 * v + 1] = uy - py;
        px = ux;
        py = uy;
    }
    return 0;
}

/* Knots of a feature: chord parameters t and coordinates z minus the mean,
 * and the per-feature fields of s but the moments.  Returns 0, or 1 if the
 * length has no finite reciprocal. */
static int span_knots(const contour *c, span *s, double *t, double *z) {
    const int64_t n = c->n, m = s->n_seg;
    const double *p = c->pts;
    const double cx = c->cx, cy = c->cy;
    double len = 0.0, sx = 0.0, sy = 0.0;
    int64_t v = s->v0;
    double x0 = p[2 * v] - cx, y0 = p[2 * v + 1] - cy;
    const double fx = x0, fy = y0;
    if (!s->point) {
        for (int64_t k = 0; k < m; ++k) {
            const double e = c->edge[v];
            if (++v == n) v = 0;
            const double x1 = p[2 * v] - cx, y1 = p[2 * v + 1] - cy;
            len += e;
            sx += e * (x0 + x1);
            sy += e * (y0 + y1);
            x0 = x1;
            y0 = y1;
        }
    }
    s->length = len;
    s->inv_length = len > 0.0 ? 1.0 / len : 0.0;
    if (!(s->inv_length <= DBL_MAX)) return 1;
    s->mx = len > 0.0 ? sx / (2.0 * len) : fx;
    s->my = len > 0.0 ? sy / (2.0 * len) : fy;

    /* t_k = min(cum_k / L, 1) through the reciprocal; cross_sum reads these. */
    double cum = 0.0;
    v = s->v0;
    t[0] = 0.0;
    z[0] = (p[2 * v] - cx) - s->mx;
    z[1] = (p[2 * v + 1] - cy) - s->my;
    for (int64_t k = 1; k <= m; ++k) {
        if (!s->point) {
            cum += c->edge[v];
            if (++v == n) v = 0;
        }
        const double tk = cum * s->inv_length;
        t[k] = len > 0.0 ? (tk < 1.0 ? tk : 1.0) : 1.0;
        z[2 * k] = (p[2 * v] - cx) - s->mx;
        z[2 * k + 1] = (p[2 * v + 1] - cy) - s->my;
    }
    t[m] = 1.0;
    t[m + 1] = t[m + 2] = INFINITY;
    s->ex = z[2 * m];
    s->ey = z[2 * m + 1];
    s->tx = s->ty = 0.0;
    if (!s->point) unit_tangent(c, (s->v0 + m - 1) % n, &s->tx, &s->ty);
    return 0;
}

/* Mean and second central moment of the centred feature. */
static void span_moments(span *s, const double *t, const double *z) {
    double mux = 0.0, muy = 0.0, sq = 0.0;
    for (int64_t k = 0; k < s->n_seg; ++k) {
        const double d = t[k + 1] - t[k];
        const double x0 = z[2 * k], y0 = z[2 * k + 1], x1 = z[2 * k + 2], y1 = z[2 * k + 3];
        mux += d * (x0 + x1);
        muy += d * (y0 + y1);
        sq += d * (x0 * x0 + y0 * y0 + (x0 * x1 + y0 * y1) + x1 * x1 + y1 * y1);
    }
    s->mux = mux / 2.0;
    s->muy = muy / 2.0;
    s->s_zz = sq / 3.0 - (s->mux * s->mux + s->muy * s->muy);
}

/* The cubic WW on every segment, and the bucket table that finds a segment. */
static void build_table(const span *s, table *tab) {
    const int64_t m = s->n_seg;
    const double *t = tab->t, *z = tab->z;
    double *poly = tab->poly;
    double wr = 0.0, wi = 0.0, wwr = 0.0, wwi = 0.0;
    for (int64_t j = 0; j <= m; ++j) {
        const double x0 = z[2 * j], y0 = z[2 * j + 1];
        double sx = 0.0, sy = 0.0;
        double *c = poly + 8 * j;
        c[0] = wwr;
        c[1] = wwi;
        c[2] = wr;
        c[3] = wi;
        c[4] = 0.5 * x0;
        c[5] = 0.5 * y0;
        if (j < m) {
            const double x1 = z[2 * j + 2], y1 = z[2 * j + 3];
            const double d = t[j + 1] - t[j];
            if (d > 0.0) {
                const double inv = 1.0 / d;
                sx = (x1 - x0) * inv;
                sy = (y1 - y0) * inv;
            }
            /* From the knots rather than the slope: exact on short segments. */
            wwr += d * wr + d * d * (2.0 * x0 + x1) * ONE_SIXTH;
            wwi += d * wi + d * d * (2.0 * y0 + y1) * ONE_SIXTH;
            wr += d * (x0 + x1) * 0.5;
            wi += d * (y0 + y1) * 0.5;
        }
        c[6] = sx * ONE_SIXTH;
        c[7] = sy * ONE_SIXTH;
    }
    /* A query q starts its scan at bucket[(int)(q * n_b)]: the last knot
     * whose own bucket is lower, so whose t < q (the product rounds
     * monotonically), or knot 0.  Each knot marks the bucket after its own,
     * then a running maximum fills the rest: no data-dependent branches. */
    const int64_t n_b = BUCKETS_PER_SEGMENT * m;
    const double scale = (double)n_b;
    int32_t *bucket = tab->bucket;
    for (int64_t b = 0; b <= n_b + 1; ++b) bucket[b] = 0;
    for (int64_t k = 0; k <= m; ++k) bucket[(int64_t)(t[k] * scale) + 1] = (int32_t)k; /* slot n_b + 1 spare */
    for (int64_t b = 1; b <= n_b; ++b) bucket[b] = bucket[b] > bucket[b - 1] ? bucket[b] : bucket[b - 1];
    tab->n_b = n_b;
    /* A query in bucket b lies after knot bucket[b] and at most as many
     * knots further as bucket b holds: bucket[b + 1] - bucket[b], and for the
     * last bucket the knots from bucket[n_b] to m. */
    int64_t crowd = m - tab->bucket[n_b];
    for (int64_t b = 0; b < n_b; ++b) {
        const int64_t in_b = (int64_t)tab->bucket[b + 1] - tab->bucket[b];
        crowd = in_b > crowd ? in_b : crowd;
    }
    tab->crowd = crowd;
}

/* int conj(x) y dt for feature e of contour c (x, knots q) and the tabulated
 * feature l (y).  Two passes, the segment of y under every inner knot of x
 * and then the cubics, so that neither waits on the other's loads. */
static void cross_sum(const contour *c, const span *e, const double *q, const span *l, const table *tab,
                      int32_t *seg, double *re, double *im) {
    const double *t = tab->t, *poly = tab->poly, *turn = c->turn;
    const int32_t *bucket = tab->bucket;
    const double scale = (double)tab->n_b;
    const int64_t m = e->length > 0.0 ? e->n_seg : 1; /* inner knots 1 .. m - 1 */
    /* The segment lies at most tab->crowd knots after the bucket's start;
     * t is sorted, so two tests can run side by side. */
    if (tab->crowd <= 2) {
        for (int64_t k = 1; k < m; ++k) {
            const double qk = q[k];
            const int64_t j0 = bucket[(int64_t)(qk * scale)];
            seg[k] = (int32_t)(j0 + (t[j0 + 1] <= qk) + (t[j0 + 2] <= qk));
        }
    } else {
        for (int64_t k = 1; k < m; ++k) {
            const double qk = q[k];
            const int64_t j0 = bucket[(int64_t)(qk * scale)];
            int64_t j = j0 + (t[j0 + 1] <= qk) + (t[j0 + 2] <= qk);
            while (t[j + 1] <= qk) ++j;
            seg[k] = (int32_t)j;
        }
    }
    /* conj(turn) WW as turn_re (WW_re, WW_im) and turn_im (WW_re, WW_im):
     * the same operations on both halves, two at a time where SSE2 is. */
    const int64_t wrap = c->n - e->v0; /* knot k is vertex v0 + k, less n from k = wrap on */
#ifdef SM_SSE2
    __m128d acc_a = _mm_setzero_pd(), acc_b = _mm_setzero_pd();
#else
    double ar = 0.0, ai = 0.0, br = 0.0, bi = 0.0;
#endif
    for (int part = 0; part < 2; ++part) {
        const int64_t k0 = part == 0 ? 1 : (wrap > 1 ? wrap : 1);
        const int64_t k1 = part == 0 ? (wrap < m ? wrap : m) : m;
        const int64_t v0 = part == 0 ? e->v0 : e->v0 - c->n;
        for (int64_t k = k0; k < k1; ++k) {
            const int64_t j = seg[k];
            const double *p = poly + 8 * j;
            const double *tn = turn + 2 * (v0 + k);
            const double u = q[k] - t[j];
#ifdef SM_SSE2
            const __m128d uu = _mm_set1_pd(u);
            __m128d h = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(p + 6), uu), _mm_loadu_pd(p + 4));
            h = _mm_add_pd(_mm_mul_pd(h, uu), _mm_loadu_pd(p + 2));
            h = _mm_add_pd(_mm_mul_pd(h, uu), _mm_loadu_pd(p));
            acc_a = _mm_add_pd(acc_a, _mm_mul_pd(_mm_set1_pd(tn[0]), h));
            acc_b = _mm_add_pd(acc_b, _mm_mul_pd(_mm_set1_pd(tn[1]), h));
#else
            const double pr = ((p[6] * u + p[4]) * u + p[2]) * u + p[0];
            const double pi = ((p[7] * u + p[5]) * u + p[3]) * u + p[1];
            ar += tn[0] * pr;
            ai += tn[0] * pi;
            bi += tn[1] * pr;
            br += tn[1] * pi;
#endif
        }
    }
#ifdef SM_SSE2
    double sa[2], sb[2];
    _mm_storeu_pd(sa, acc_a);
    _mm_storeu_pd(sb, acc_b);
    double ar = sa[0], ai = sa[1];
    const double bi = sb[0], br = sb[1];
#endif
    /* The end, where dx/dt drops from L * tangent to 0, and the boundary
     * term conj(x(1)) Y(1). */
    const double *end = poly + 8 * l->n_seg;
    ar += br - (e->tx * end[0] + e->ty * end[1]);
    ai -= bi + (e->tx * end[1] - e->ty * end[0]);
    *re = e->length * ar + (e->ex * end[2] + e->ey * end[3]);
    *im = e->length * ai + (e->ex * end[3] - e->ey * end[2]);
}

/* Knots (t, z) on segment k, linearly interpolated at parameter q. */
static void interp(const double *t, const double *z, int64_t k, double q, double *x, double *y) {
    const double dt = t[k + 1] - t[k];
    const double u = dt > 0.0 ? (q - t[k]) / dt : 0.0;
    *x = z[2 * k] + u * (z[2 * k + 2] - z[2 * k]);
    *y = z[2 * k + 1] + u * (z[2 * k + 3] - z[2 * k + 1]);
}

/* E_min of the fit a z + c of feature (t1, z1) onto feature (t2, z2): the
 * integral of |a (z - mu_z) - (w - mu_w)|^2 on the merged knots. */
static double residual_energy(const span *s1, const double *t1, const double *z1, const span *s2,
                              const double *t2, const double *z2, double ar, double ai) {
    const int64_t n1 = s1->n_seg, n2 = s2->n_seg;
    int64_t i = 0, j = 0;
    double t0 = 0.0;
    double x = z1[0] - s1->mux, y = z1[1] - s1->muy;
    double r0 = ar * x - ai * y - (z2[0] - s2->mux), i0 = ar * y + ai * x - (z2[1] - s2->muy);
    double acc = 0.0;
    while (i < n1 || j < n2) {
        const double ta = t1[i + 1], tb = t2[j + 1]; /* +inf past the end */
        double tn, zx, zy, wx, wy;
        if (ta <= tb) {
            tn = ta;
            zx = z1[2 * i + 2];
            zy = z1[2 * i + 3];
            ++i;
            if (tb == ta) {
                wx = z2[2 * j + 2];
                wy = z2[2 * j + 3];
                ++j;
            } else if (j >= n2) { /* w has ended (knots repeated at t = 1): its last knot */
                wx = z2[2 * n2];
                wy = z2[2 * n2 + 1];
            } else {
                interp(t2, z2, j, tn, &wx, &wy);
            }
        } else {
            tn = tb;
            wx = z2[2 * j + 2];
            wy = z2[2 * j + 3];
            if (i >= n1) { /* z has ended: its last knot */
                zx = z1[2 * n1];
                zy = z1[2 * n1 + 1];
            } else {
                interp(t1, z1, i, tn, &zx, &zy);
            }
            ++j;
        }
        x = zx - s1->mux;
        y = zy - s1->muy;
        const double r1 = ar * x - ai * y - (wx - s2->mux), i1 = ar * y + ai * x - (wy - s2->muy);
        acc += (tn - t0) * (r0 * r0 + i0 * i0 + (r0 * r1 + i0 * i1) + r1 * r1 + i1 * i1);
        t0 = tn;
        r0 = r1;
        i0 = i1;
    }
    return acc / 3.0;
}

/* Spans of the features [start, end]; max_seg and knots: the longest and the
 * sum of their segment counts. */
static void init_spans(const contour *c, const int64_t *bounds, int64_t n_feat, int closed, span *s,
                       int64_t *max_seg, int64_t *knots) {
    *max_seg = 1;
    *knots = 0;
    for (int64_t f = 0; f < n_feat; ++f) {
        const int64_t a = bounds[2 * f];
        int64_t b = bounds[2 * f + 1];
        if (closed && b <= a) b += c->n; /* end == start: the whole loop */
        s[f].v0 = a;
        s[f].point = b == a;
        s[f].n_seg = b > a ? b - a : 1;
        if (s[f].n_seg > *max_seg) *max_seg = s[f].n_seg;
        *knots += s[f].n_seg;
    }
}

/* Sub-arrays of one allocation, each padded to a multiple of 64 bytes (a cache line). */
static size_t round_up(size_t bytes) { return (bytes + 63) & ~(size_t)63; }

static void *carve(char **cursor, size_t bytes) {
    void *p = *cursor;
    *cursor += round_up(bytes);
    return p;
}

enum { N_ARRAYS = 11 };

/* Moments of every pair (f, g) of the features [start, end] of contour 1
 * (pts1: n1 points, bounds1: (F1, 2)) and of contour 2, both closed or both
 * open, bounds as in similarity_table; F1, F2 >= 1, n1, n2 >= 2.
 *
 * out (3 F1 F2 + 2 (F1 + F2)) receives, in this order: S_zw (F1, F2) as
 * re/im pairs; E_res (F1, F2), the residual integral of the fit where
 * S_ww - |S_zw|^2 / S_zz <= refine_rel * S_ww and
 * S_zz > (degenerate_rel * max(length1, length2))^2, else NaN; S_zz and the
 * chord length of each feature of contour 1 (F1 each); the same for
 * contour 2 (F2 each).
 *
 * The caller validates the bounds.  Returns 0; 1 if out of memory, 2 if a
 * feature is too long, 3 if a coordinate, a length or its reciprocal is not
 * finite (the numpy path then decides).  Only the pairs with
 * need[f * F2 + g] != 0 are computed (need NULL: all); S_zw and E_res of the
 * others are NaN. */
SM_EXPORT int64_t sm_similarity_moments_masked(const double *pts1, int64_t n1,
                                               const int64_t *bounds1, int64_t f1,
                                               const double *pts2, int64_t n2,
                                               const int64_t *bounds2, int64_t f2, int64_t closed,
                                               double refine_rel, double degenerate_rel,
                                               const int8_t *need, double *out) {
    contour c1 = {pts1, n1, 0.0, 0.0, NULL, NULL}, c2 = {pts2, n2, 0.0, 0.0, NULL, NULL};
    const int cl = closed != 0;
    const size_t d8 = sizeof(double);
    const size_t span_bytes = round_up((size_t)f1 * sizeof(span)) + (size_t)f2 * sizeof(span);
    char *spans = (char *)malloc(span_bytes);
    if (spans == NULL) return 1;
    char *cur = spans;
    span *sp1 = (span *)carve(&cur, (size_t)f1 * sizeof(span)), *sp2 = (span *)cur;
    int64_t max1, max2, knots1, knots2;
    init_spans(&c1, bounds1, f1, cl, sp1, &max1, &knots1);
    init_spans(&c2, bounds2, f2, cl, sp2, &max2, &knots2);
    if (max1 >= MAX_SEGMENTS || max2 >= MAX_SEGMENTS) {
        free(spans);
        return 2;
    }

    /* One contour's features are tabulated one at a time, the other's are
     * swept against each table: F_tabulated * knots_swept cubics in all. */
    const int sweep1 = (double)f2 * (double)knots1 <= (double)f1 * (double)knots2;
    contour *cs = sweep1 ? &c1 : &c2, *ct = sweep1 ? &c2 : &c1;
    span *ss = sweep1 ? sp1 : sp2, *st = sweep1 ? sp2 : sp1;
    const int64_t fs = sweep1 ? f1 : f2, ft = sweep1 ? f2 : f1;
    const size_t nk_t = (size_t)(sweep1 ? max2 : max1) + 3, nk_s = (size_t)(sweep1 ? max1 : max2) + 3;
    /* The knots of all swept features are kept: every table reads them. */
    const size_t all_s = (size_t)(sweep1 ? knots1 : knots2) + 3 * (size_t)fs;
    const size_t sizes[N_ARRAYS] = {
        (size_t)n1 * d8,        (size_t)n2 * d8, 2 * (size_t)cs->n * d8, (size_t)fs * sizeof(int64_t),
        all_s * d8,             2 * nk_s * d8,   nk_s * sizeof(int32_t), nk_t * d8,
        2 * nk_t * d8,          8 * nk_t * d8,   ((size_t)BUCKETS_PER_SEGMENT * nk_t + 2) * sizeof(int32_t)};
    size_t bytes = 0;
    for (int i = 0; i < N_ARRAYS; ++i) bytes += round_up(sizes[i]);
    char *block = (char *)malloc(bytes);
    if (block == NULL) {
        free(spans);
        return 1;
    }
    cur = block;
    table tab;
    memset(&tab, 0, sizeof tab); /* built before any pair reads it; zeroed for the compiler */
    c1.edge = (double *)carve(&cur, sizes[0]);
    c2.edge = (double *)carve(&cur, sizes[1]);
    cs->turn = (double *)carve(&cur, sizes[2]);
    int64_t *q_first = (int64_t *)carve(&cur, sizes[3]); /* swept feature f's knots at q + q_first[f] */
    double *q = (double *)carve(&cur, sizes[4]);
    double *qz = (double *)carve(&cur, sizes[5]);
    int32_t *seg = (int32_t *)carve(&cur, sizes[6]);
    tab.t = (double *)carve(&cur, sizes[7]);
    tab.z = (double *)carve(&cur, sizes[8]);
    tab.poly = (double *)carve(&cur, sizes[9]);
    tab.bucket = (int32_t *)carve(&cur, sizes[10]);

    int status = contour_arrays(&c1, cl) | contour_arrays(&c2, cl);
    for (int64_t f = 0, at = 0; f < fs && status == 0; ++f) {
        q_first[f] = at;
        status = span_knots(cs, &ss[f], q + at, qz);
        if (status == 0) span_moments(&ss[f], q + at, qz);
        at += ss[f].n_seg + 3;
    }
    for (int64_t l = 0; l < ft && status == 0; ++l) {
        span *s = &st[l];
        status = span_knots(ct, s, tab.t, tab.z);
        if (status != 0) break;
        span_moments(s, tab.t, tab.z);
        int wanted = need == NULL;
        for (int64_t e = 0; e < fs && !wanted; ++e) wanted = need[sweep1 ? e * f2 + l : l * f2 + e] != 0;
        if (wanted) build_table(s, &tab);
        for (int64_t e = 0; e < fs; ++e) {
            const span *a = sweep1 ? &ss[e] : s, *b = sweep1 ? s : &ss[e];
            double re, im;
            if (need != NULL && !need[sweep1 ? e * f2 + l : l * f2 + e]) {
                const int64_t p = sweep1 ? e * f2 + l : l * f2 + e;
                out[2 * p] = out[2 * p + 1] = out[2 * f1 * f2 + p] = NAN;
                continue;
            }
            cross_sum(cs, &ss[e], q + q_first[e], s, &tab, seg, &re, &im);
            if (!sweep1) im = -im; /* int conj(z) w = conj(int conj(w) z) */
            /* The moment about the means. */
            re -= a->mux * b->mux + a->muy * b->muy;
            im -= a->mux * b->muy - a->muy * b->mux;
            const int64_t p = sweep1 ? e * f2 + l : l * f2 + e;
            out[2 * p] = re;
            out[2 * p + 1] = im;
            double *e_res = out + 2 * f1 * f2 + p;
            *e_res = NAN;
            const double len = a->length > b->length ? a->length : b->length;
            const double eps = (degenerate_rel * len) * (degenerate_rel * len);
            if (a->s_zz > eps) {
                const double e_min = b->s_zz - (re * re + im * im) / a->s_zz;
                if (e_min <= refine_rel * b->s_zz) {
                    const double *qe = q + q_first[e], ar = re / a->s_zz, ai = im / a->s_zz;
                    span_knots(cs, &ss[e], q + q_first[e], qz); /* the same knots, and their z */
                    *e_res = sweep1 ? residual_energy(a, qe, qz, b, tab.t, tab.z, ar, ai)
                                    : residual_energy(a, tab.t, tab.z, b, qe, qz, ar, ai);
                }
            }
        }
    }
    double *per_feature = out + 3 * f1 * f2;
    for (int64_t f = 0; f < f1 && status == 0; ++f) {
        per_feature[f] = sp1[f].s_zz;
        per_feature[f1 + f] = sp1[f].length;
    }
    for (int64_t g = 0; g < f2 && status == 0; ++g) {
        per_feature[2 * f1 + g] = sp2[g].s_zz;
        per_feature[2 * f1 + f2 + g] = sp2[g].length;
    }
    free(block);
    free(spans);
    return status == 0 ? 0 : 3;
}
