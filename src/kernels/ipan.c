/* IPAN99 passes 1 and 2 on one polyline (Chetverikov & Szabo 1999).
 *
 * The numpy twin is shapemorph.features.ipan, whose docstrings define the
 * semantics.  This file builds the same walk (the curve and its reversal,
 * each with a second lap if closed, arc lengths summed in numpy's order),
 * finds the same admissible samples with the same floating-point tests, and
 * takes the same three routes to the smallest opening angle: the ends of
 * monotone arms; else the facing ends about the cut opposite the bisector;
 * else the closest cross pair in direction order.  Where numpy ranks every
 * sample, this file ranks only those that can be extremes (see
 * arm_extremes), with numpy's formula, so the same samples win.  The last
 * route orders directions by cross products rather than arctan2; the two
 * agree but for directions within rounding of each other, where numpy's
 * own choice depends on its arctan2 and sort.
 *
 * Pass 1 returns cosines; the caller takes numpy's arccos so that both paths
 * round the angle alike.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"

#if defined(__SSE2__) || defined(_M_X64) || defined(_M_AMD64)
#include <emmintrin.h>
#define SM_SSE2 1
#endif
#if defined(_MSC_VER)
#include <intrin.h>
#endif

#define SM_PI 3.141592653589793
#define SM_TWO_PI (2.0 * SM_PI)
/* Sharpness values are compared after rounding to this many radians. */
#define SM_TIE_RAD 1e-9
/* Turning angles below this count as straight when testing an arm for convexity. */
#define SM_STRAIGHT_RAD 1e-12

SM_EXPORT int64_t sm_ipan_cos(const double *points, int64_t n, int64_t closed, double d_min,
                              double d_max, double *cos_alpha, int64_t *runs);
SM_EXPORT int64_t sm_ipan_suppress(int64_t n, int64_t closed, const double *sigma,
                                   const int64_t *runs, int64_t *kept, int64_t *n_kept);

/* Both directions of travel, unrolled so that arms never wrap (see ipan._Walk). */
typedef struct {
    int64_t n, size, total;
    int closed;
    double *x, *y, *s, *turn_sum;
    int64_t *n_left, *n_right;
    double length, block_end[2];
} walk_t;

/* One arm: where its admissible samples are (see ipan._Arms). */
typedef struct {
    int64_t pos, st, vstar, end, k1;
    double cap;
    int simple, nonempty;
    double lo[2], hi[2];
} arm_t;

typedef struct {
    double d_min, d_max, h, inv_h, dmin2, dmax2;
    int64_t k0, k_cap; /* k_cap: last grid step within a closed curve's cap */
} window_t;

typedef struct {
    double vx, vy, theta; /* theta: atan2, only far from unit size */
    int side, lower;      /* lower: atan2 in [-pi, 0) */
} sample_t;

/* A vertex's samples for the exact test, and their order by direction. */
typedef struct {
    sample_t *v;
    int64_t *idx, *tmp, *ends;
    int64_t size, cap;
    int fast; /* order by cross products (else by atan2) */
} samples_t;

/* numpy's float64 -> int64 cast on x86: out of range and NaN give INT64_MIN. */
static int64_t to_i64(double v)
{
    if (!(v > -9223372036854775808.0 && v < 9223372036854775808.0)) return INT64_MIN;
    return (int64_t)v;
}

static int64_t max_i64(int64_t a, int64_t b) { return a > b ? a : b; }
static int64_t min_i64(int64_t a, int64_t b) { return a < b ? a : b; }

/* np.maximum: NaN wins. */
static double max_nan(double a, double b)
{
    if (a != a) return a;
    if (b != b) return b;
    return a > b ? a : b;
}

/* np.mod for a positive divisor (Python semantics). */
static double py_mod(double a, double b)
{
    double m = fmod(a, b);
    if (m != 0.0) {
        if ((b < 0) != (m < 0)) m += b;
    } else {
        m = copysign(0.0, b);
    }
    return m;
}

/* Cosine of the angle at p of triangle (p + a, p, p + b), by the law of cosines. */
static double cos_angle(double ax, double ay, double bx, double by)
{
    double a2 = ax * ax + ay * ay;
    double b2 = bx * bx + by * by;
    double cx = ax - bx, cy = ay - by;
    double c2 = cx * cx + cy * cy;
    double c = (a2 + b2 - c2) / (2.0 * sqrt(a2 * b2));
    return c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c); /* NaN passes, as np.clip */
}

static void walk_free(walk_t *w)
{
    free(w->x);
    free(w->y);
    free(w->s);
    free(w->turn_sum);
    free(w->n_left);
    free(w->n_right);
}

/* The unrolled walk of ipan._make_walk, value for value. */
static int walk_make(walk_t *w, const double *pts, int64_t n, int closed)
{
    int64_t size = closed ? 2 * n + 1 : n;
    int64_t total = 2 * size, n_edges = closed ? n : n - 1;
    int64_t j, b;
    double *len = NULL, *turn = NULL, *tau = NULL;
    memset(w, 0, sizeof(*w));
    w->n = n;
    w->size = size;
    w->total = total;
    w->closed = closed;
    w->x = (double *)malloc((size_t)total * sizeof(double));
    w->y = (double *)malloc((size_t)total * sizeof(double));
    w->s = (double *)malloc((size_t)total * sizeof(double));
    w->turn_sum = (double *)malloc((size_t)(total + 1) * sizeof(double));
    w->n_left = (int64_t *)malloc((size_t)(total + 1) * sizeof(int64_t));
    w->n_right = (int64_t *)malloc((size_t)(total + 1) * sizeof(int64_t));
    len = (double *)malloc((size_t)(n_edges > 0 ? n_edges : 1) * sizeof(double));
    turn = (double *)malloc((size_t)n * sizeof(double));
    tau = (double *)malloc((size_t)total * sizeof(double));
    if (!w->x || !w->y || !w->s || !w->turn_sum || !w->n_left || !w->n_right || !len || !turn ||
        !tau) {
        free(len);
        free(turn);
        free(tau);
        walk_free(w);
        return 1;
    }
    /* Edge k runs from vertex k to k + 1; the reversal walks the same edges
     * negated, which hypot and the turning angle see exactly. */
    for (j = 0; j < n_edges; ++j) {
        int64_t k = j + 1 < n ? j + 1 : 0;
        len[j] = hypot(pts[2 * k] - pts[2 * j], pts[2 * k + 1] - pts[2 * j + 1]);
    }
    for (j = 0; j < n; ++j) {
        int64_t jp, jn;
        double ax, ay, bx, by;
        turn[j] = 0.0;
        if (!closed && (j == 0 || j == n - 1)) continue;
        jp = j > 0 ? j - 1 : n - 1;
        jn = j + 1 < n ? j + 1 : 0;
        ax = pts[2 * j] - pts[2 * jp];
        ay = pts[2 * j + 1] - pts[2 * jp + 1];
        bx = pts[2 * jn] - pts[2 * j];
        by = pts[2 * jn + 1] - pts[2 * j + 1];
        turn[j] = atan2(ax * by - ay * bx, ax * bx + ay * by);
    }
    for (b = 0; b < 2; ++b) {
        double *x = w->x + b * size, *y = w->y + b * size, *s = w->s + b * size;
        double *t = tau + b * size;
        for (j = 0; j < size; ++j) {
            /* ext = block, block, block[0] when closed: vertex j mod n. */
            int64_t v = j >= 2 * n ? j - 2 * n : (j >= n ? j - n : j);
            if (b) v = n - 1 - v;
            x[j] = pts[2 * v];
            y[j] = pts[2 * v + 1];
            t[j] = (j == 0 || j == size - 1) ? 0.0 : (b ? -turn[v] : turn[v]);
        }
        s[0] = 0.0;
        for (j = 0; j + 1 < size; ++j) {
            /* Block 0 edge j is edge j mod n; block 1 walks edge n - 2 - (j mod n)
             * reversed (mod n: the closing edge n - 1 after vertex 0). */
            int64_t m = j >= n ? j - n : j;
            int64_t e = b ? (m <= n - 2 ? n - 2 - m : n - 1) : m;
            s[j + 1] = s[j] + len[e];
        }
        w->block_end[b] = s[size - 1];
    }
    w->length = closed ? w->s[n] : w->s[size - 1];
    {
        /* A gap no arm can bridge; one perimeter keeps both directions' caps identical. */
        double shift = w->block_end[0] + w->length;
        for (j = size; j < total; ++j) w->s[j] += shift;
    }
    w->turn_sum[0] = 0.0;
    w->n_left[0] = w->n_right[0] = 0;
    for (j = 0; j < total; ++j) {
        w->turn_sum[j + 1] = w->turn_sum[j] + tau[j];
        w->n_left[j + 1] = w->n_left[j] + (tau[j] > SM_STRAIGHT_RAD);
        w->n_right[j + 1] = w->n_right[j] + (tau[j] < -SM_STRAIGHT_RAD);
    }
    free(len);
    free(turn);
    free(tau);
    return 0;
}

/* Point at arc position `arc` (ipan._point_at); `seg` is a starting guess, updated. */
static void point_at(const walk_t *w, double arc, int64_t *seg, double *px, double *py)
{
    const double *s = w->s;
    int64_t k = *seg, top = w->total - 2;
    double frac;
    if (k > top) k = top;
    if (k < 0) k = 0;
    /* The last k with s[k] <= arc, clipped to [0, total - 2], as searchsorted(right) - 1. */
    while (k > 0 && s[k] > arc) --k;
    while (k < top && s[k + 1] <= arc) ++k;
    *seg = k;
    frac = (arc - s[k]) / (s[k + 1] - s[k]);
    *px = w->x[k] + frac * (w->x[k + 1] - w->x[k]);
    *py = w->y[k] + frac * (w->y[k + 1] - w->y[k]);
}

/* Index of the lowest set bit of a nonzero word. */
static int lowest_bit(uint64_t v)
{
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(v);
#elif defined(_MSC_VER) && (defined(_M_X64) || defined(_M_ARM64))
    unsigned long i;
    _BitScanForward64(&i, v);
    return (int)i;
#else
    int i = 0;
    while (!(v & 1)) v >>= 1, ++i;
    return i;
#endif
}

/* The steps of an arm from vertex j - 1 to j, for count <= 64 steps from j0,
 * as bit masks: bit i for the step into vertex j0 + i.  ok: that vertex is
 * admissible; side: it lies left of r; pos / neg: the step turns surely
 * counter-clockwise / clockwise seen from p (|cross| > thr). */
typedef struct {
    uint64_t ok, side, pos, neg;
} steps_t;

static void step_bits(const double *x, const double *y, int64_t j0, int count, double px,
                      double py, double rx, double ry, double dmin2, double thr, steps_t *out)
{
    uint64_t ok = 0, side = 0, pos = 0, neg = 0;
    int i = 0;
#ifdef SM_SSE2
    const __m128d vpx = _mm_set1_pd(px), vpy = _mm_set1_pd(py);
    const __m128d vrx = _mm_set1_pd(rx), vry = _mm_set1_pd(ry);
    const __m128d vmin = _mm_set1_pd(dmin2), vthr = _mm_set1_pd(thr), vnthr = _mm_set1_pd(-thr);
    const __m128d zero = _mm_setzero_pd();
    for (; i + 2 <= count; i += 2) {
        const int64_t j = j0 + i;
        /* (vertex j - 1, j) and (j, j + 1) relative to p. */
        __m128d ax = _mm_sub_pd(_mm_loadu_pd(x + j - 1), vpx);
        __m128d ay = _mm_sub_pd(_mm_loadu_pd(y + j - 1), vpy);
        __m128d bx = _mm_sub_pd(_mm_loadu_pd(x + j), vpx);
        __m128d by = _mm_sub_pd(_mm_loadu_pd(y + j), vpy);
        __m128d d2 = _mm_add_pd(_mm_mul_pd(bx, bx), _mm_mul_pd(by, by));
        __m128d s = _mm_sub_pd(_mm_mul_pd(vrx, by), _mm_mul_pd(vry, bx));
        __m128d cr = _mm_sub_pd(_mm_mul_pd(ax, by), _mm_mul_pd(ay, bx));
        ok |= (uint64_t)_mm_movemask_pd(_mm_cmpge_pd(d2, vmin)) << i;
        side |= (uint64_t)_mm_movemask_pd(_mm_cmpgt_pd(s, zero)) << i;
        pos |= (uint64_t)_mm_movemask_pd(_mm_cmpgt_pd(cr, vthr)) << i;
        neg |= (uint64_t)_mm_movemask_pd(_mm_cmplt_pd(cr, vnthr)) << i;
    }
#endif
    for (; i < count; ++i) {
        const int64_t j = j0 + i;
        double ax = x[j - 1] - px, ay = y[j - 1] - py, bx = x[j] - px, by = y[j] - py;
        double d2 = bx * bx + by * by, s = rx * by - ry * bx, cr = ax * by - ay * bx;
        ok |= (uint64_t)(d2 >= dmin2) << i;
        side |= (uint64_t)(s > 0) << i;
        pos |= (uint64_t)(cr > thr) << i;
        neg |= (uint64_t)(cr < -thr) << i;
    }
    out->ok = ok, out->side = side, out->pos = pos, out->neg = neg;
}

/* A bound on how far a computed arc-length difference (up to `length`) may
 * fall below the true one, with room to spare. */
static double arc_margin(const walk_t *w, double length)
{
    return 1e-6 * length + 1e-15 * (double)w->total * fabs(w->s[w->total - 1]);
}

/* First vertex m in [start, stop) outside the disc of `radius` about vertex p
 * (distance > radius if strict, else >= radius); stop if none. */
static int64_t first_outside(const walk_t *w, int64_t p, int64_t start, int64_t stop,
                             double radius, int strict)
{
    const double *x = w->x, *y = w->y, *s = w->s;
    const double px = x[p], py = y[p], r2 = radius * radius;
    /* Distance changes no faster than arc length, so from a vertex at
     * distance d every vertex less than radius - d further along is inside.
     * The margin covers the rounding of the summed arc lengths. */
    const double margin = arc_margin(w, radius);
    int64_t m = start;
    while (m < stop) {
        double dx = x[m] - px, dy = y[m] - py;
        double d2 = dx * dx + dy * dy;
        if (strict ? d2 > r2 : d2 >= r2) return m;
        if (d2 < 0.81 * r2 && m + 1 < stop) {
            double reach = s[m] + (radius - sqrt(d2)) - margin;
            if (s[m + 1] <= reach) {
                /* Gallop, then bisect, to the first vertex beyond reach. */
                int64_t lo = m + 1, step = 1, hi;
                while (lo + step < stop && s[lo + step] <= reach) {
                    lo += step;
                    step *= 2;
                }
                hi = min_i64(lo + step, stop);
                while (hi - lo > 1) {
                    int64_t mid = lo + (hi - lo) / 2;
                    if (s[mid] <= reach)
                        lo = mid;
                    else
                        hi = mid;
                }
                m = hi;
                continue;
            }
        }
        ++m;
    }
    return stop;
}

/* Arc offset from vertex p where edge (b - 1, b) leaves the radius disc (ipan._crossing). */
static double crossing(const walk_t *w, int64_t p, int64_t b, double radius)
{
    int64_t a = b - 1;
    double ax = w->x[a] - w->x[p], ay = w->y[a] - w->y[p];
    double ex = w->x[b] - w->x[a], ey = w->y[b] - w->y[a];
    double qa = ex * ex + ey * ey;
    double qb = ax * ex + ay * ey;
    double qc = ax * ax + ay * ay - radius * radius;
    double disc = qb * qb - qa * qc;
    double u = (-qb + sqrt(disc > 0.0 || disc != disc ? disc : 0.0)) / qa;
    u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    return (w->s[a] - w->s[p]) + u * sqrt(qa);
}

/* Last grid step k with k h <= limit, as numpy's floor-then-fix. */
static int64_t last_step_within(double limit, double h)
{
    int64_t k = to_i64(floor(limit / h));
    k += (double)(k + 1) * h <= limit;
    k -= (double)k * h > limit;
    return k;
}

/* Last grid step strictly before arc offset `limit`. */
static int64_t last_step_before(double limit, double h)
{
    int64_t k = to_i64(floor(limit / h));
    k -= (double)k * h >= limit;
    return k;
}

/* Settle a grid step whose closed-form value fell on an integer (ipan._grid_run_end). */
static int64_t grid_run_end(const walk_t *w, int64_t p, int64_t k, double h, double radius,
                            int outward, int64_t *seg)
{
    const double r2 = radius * radius;
    int i;
    for (i = 0; i < 3; ++i) {
        int64_t ks = outward ? k - 1 + i : k + 1 - i;
        double gx, gy, dx, dy, d2;
        if (ks < 0) continue;
        point_at(w, w->s[p] + (double)ks * h, seg, &gx, &gy);
        dx = gx - w->x[p];
        dy = gy - w->y[p];
        d2 = dx * dx + dy * dy;
        if (outward ? d2 >= r2 : d2 <= r2) return ks;
    }
    return k;
}

/* First and last admissible samples of a monotone arm (ipan._monotone_ends). */
static void monotone_ends(const walk_t *w, const window_t *win, arm_t *a, double t_c)
{
    const int64_t p = a->pos, vs = a->vstar, k0 = win->k0;
    const double h = win->h, px = w->x[p], py = w->y[p];
    int64_t j1 = first_outside(w, p, a->st, vs, win->d_min, 0);
    int64_t ka = 0, kb = 0, va, vb, seg;
    int has_vert = j1 < vs, has_grid = 0, v_first, v_last;
    double ga, gb, gax, gay, gbx, gby, fx, fy, lx, ly;
    if (h > 0) {
        double o_star = w->s[vs] - w->s[p];
        double qa = crossing(w, p, max_i64(j1, p + 1), win->d_min) / h;
        double qb = t_c / h;
        int64_t k_o = last_step_before(o_star, h);
        ka = max_i64(to_i64(ceil(qa)), k0);
        kb = to_i64(floor(qb));
        /* Where a crossing falls on a grid step, rounding decides: test the samples. */
        if (fabs(qa - rint(qa)) < 1e-9) {
            seg = max_i64(j1 - 1, 0);
            ka = max_i64(grid_run_end(w, p, ka, h, win->d_min, 1, &seg), k0);
        }
        if (fabs(qb - rint(qb)) < 1e-9) {
            seg = vs - 1;
            kb = grid_run_end(w, p, kb, h, win->d_max, 0, &seg);
        }
        kb = min_i64(kb, k_o);
        has_grid = ka <= kb;
    }
    ga = w->s[p] + (double)(has_grid ? ka : 0) * h;
    gb = w->s[p] + (double)(has_grid ? kb : 0) * h;
    seg = has_grid ? max_i64(j1 - 1, p) : p;
    point_at(w, ga, &seg, &gax, &gay);
    seg = has_grid ? vs - 1 : p;
    point_at(w, gb, &seg, &gbx, &gby);
    va = j1;
    vb = max_i64(vs - 1, 0);
    v_first = has_vert && (!has_grid || w->s[va] <= ga);
    v_last = has_vert && (!has_grid || w->s[vb] >= gb);
    fx = (v_first ? w->x[va] : gax) - px;
    fy = (v_first ? w->y[va] : gay) - py;
    lx = (v_last ? w->x[vb] : gbx) - px;
    ly = (v_last ? w->y[vb] : gby) - py;
    a->nonempty = has_vert || has_grid;
    if (fx * ly - fy * lx >= 0) {
        a->lo[0] = fx, a->lo[1] = fy, a->hi[0] = lx, a->hi[1] = ly;
    } else {
        a->lo[0] = lx, a->lo[1] = ly, a->hi[0] = fx, a->hi[1] = fy;
    }
    a->k1 = has_grid ? kb : k0 - 1;
}

/* Where row r's admissible samples are (ipan._arms for one row).  The three
 * searchsorted positions only move forward from row to row. */
static void arm_make(const walk_t *w, const window_t *win, int64_t r, int64_t *i_min,
                     int64_t *i_max, int64_t *i_end, arm_t *a)
{
    const double *s = w->s, h = win->h;
    const int64_t n = w->n, total = w->total, k0 = win->k0;
    const int64_t blk = r < n ? 0 : 1;
    const int64_t pos = r < n ? r : w->size + (r - n);
    const double s0 = s[pos];
    double target, t_c = 0.0;
    int64_t end, st, start, vstar, k1, aa, bb;
    int has, one_way;
    if (w->closed) {
        a->cap = 0.5 * w->length;
        target = s0 + a->cap;
        while (*i_end < total && s[*i_end] <= target) ++*i_end;
        end = min_i64(*i_end, pos + n);
    } else {
        a->cap = w->block_end[blk] - (s0 - (blk ? s[w->size] : 0.0));
        end = blk * w->size + n;
    }
    target = s0 + win->d_min;
    while (*i_min < total && s[*i_min] < target) ++*i_min;
    st = min_i64(max_i64(*i_min - 1, pos + 1), end);
    target = s0 + win->d_max;
    while (*i_max < total && s[*i_max] <= target) ++*i_max;
    start = min_i64(max_i64(*i_max - 1, st), end);
    vstar = first_outside(w, pos, start, end, win->d_max, 1);
    has = vstar < end;
    if (h > 0) {
        /* Past the d_max crossing, grid samples on that edge fail the distance
         * test; none may lie at or beyond the vertex that ends it. */
        int64_t k_cap = w->closed ? win->k_cap : last_step_within(a->cap, h);
        k1 = k_cap;
        if (has) {
            int64_t k_o = last_step_before(s[vstar] - s0, h);
            t_c = crossing(w, pos, vstar, win->d_max);
            k1 = min_i64(min_i64(to_i64(floor(t_c / h)) + 1, k_o), k_cap);
        }
        k1 = max_i64(k1, k0 - 1);
    } else {
        k1 = k0 - 1;
    }
    a->pos = pos;
    a->st = st;
    a->vstar = vstar;
    a->end = end;
    a->k1 = k1;
    a->nonempty = 0;
    a->lo[0] = a->lo[1] = a->hi[0] = a->hi[1] = 0.0;
    /* Arms that turn one way by at most 90 degrees up to the stop. */
    aa = pos + 1;
    bb = max_i64(vstar, pos + 1);
    one_way = (w->n_left[bb] - w->n_left[aa]) == 0 || (w->n_right[bb] - w->n_right[aa]) == 0;
    a->simple = has && one_way &&
                fabs(w->turn_sum[bb] - w->turn_sum[aa]) <= 0.5 * SM_PI - 1e-9;
    if (a->simple) monotone_ends(w, win, a, t_c);
}

/* Unit direction from the arm's vertex to the point at arc d_min along it (ipan._ref_dir). */
static void ref_dir(const walk_t *w, const window_t *win, const arm_t *a, double *ux, double *uy)
{
    int64_t seg = max_i64(a->st - 1, a->pos);
    double x, y, norm;
    point_at(w, w->s[a->pos] + (win->d_min < a->cap ? win->d_min : a->cap), &seg, &x, &y);
    x -= w->x[a->pos];
    y -= w->y[a->pos];
    norm = hypot(x, y);
    if (norm == 0) norm = 1.0;
    *ux = x / norm;
    *uy = y / norm;
}

/* Per-call scratch for one arm: candidate vertex samples (ascending), runs,
 * and the intervals of plain samples between candidates. */
typedef struct {
    int64_t *cand, *run_a, *run_b, *plain_a, *plain_b;
} scratch_t;

static void scratch_free(scratch_t *sc)
{
    free(sc->cand);
    free(sc->run_a);
    free(sc->run_b);
    free(sc->plain_a);
    free(sc->plain_b);
}

static int scratch_make(scratch_t *sc, int64_t width)
{
    size_t m = (size_t)(width > 0 ? width : 1) + 1;
    sc->cand = (int64_t *)malloc(m * sizeof(int64_t));
    sc->run_a = (int64_t *)malloc(m * sizeof(int64_t));
    sc->run_b = (int64_t *)malloc(m * sizeof(int64_t));
    sc->plain_a = (int64_t *)malloc(m * sizeof(int64_t));
    sc->plain_b = (int64_t *)malloc(m * sizeof(int64_t));
    if (!sc->cand || !sc->run_a || !sc->run_b || !sc->plain_a || !sc->plain_b) {
        scratch_free(sc);
        return 1;
    }
    return 0;
}

typedef struct {
    double t_lo, t_hi, lo[2], hi[2];
    int on_cut;
} extremes_t;

/* Whether a sample faces the cut within 1.4e-3 rad.  Only such samples can
 * be on it (numpy's den <= 1e-9 |v| needs 4.5e-5 rad), and directions
 * between two that do not are clear of it by far more than rounding. */
static int near_cut(double rx, double ry, double vx, double vy, double d2)
{
    double c = rx * vx + ry * vy;
    return c < 0 && c * c >= (1.0 - 1e-6) * d2;
}

static int on_cut(double rx, double ry, double vx, double vy, double d2)
{
    double d = sqrt(d2);
    return d + rx * vx + ry * vy <= 1e-9 * d;
}

/* Fold a sample into running extremes by its exact rank (ipan._part_extremes):
 * tan(psi / 2) = (r x v) / (|v| + r . v), psi the angle from r; the first of a tie wins. */
static void fold_rank(double rx, double ry, double vx, double vy, double d2, extremes_t *e)
{
    double den = sqrt(d2) + rx * vx + ry * vy;
    double t = (rx * vy - ry * vx) / (den > 0 ? den : 1.0);
    if (t < e->t_lo) e->t_lo = t, e->lo[0] = vx, e->lo[1] = vy;
    if (t > e->t_hi) e->t_hi = t, e->hi[0] = vx, e->hi[1] = vy;
}

/* The runs of an arm's vertex samples m0 .. vs - 1 (m0 admissible), from
 * step bit masks: a run ends where a step is uncertain, changes side of r,
 * or turns against the run's direction (see arm_extremes).  Returns the
 * number of runs, or 0 if a later sample is inadmissible. */
static int64_t runs_by_bits(const double *x, const double *y, int64_t m0, int64_t vs, double px,
                            double py, double rx, double ry, double dmin2, double thr,
                            scratch_t *sc)
{
    int64_t *run_a = sc->run_a, *run_b = sc->run_b, n_runs = 0, j0;
    /* Carried from the previous step: its end's side, sure signs, and side change. */
    uint64_t side_c = rx * (y[m0] - py) - ry * (x[m0] - px) > 0;
    uint64_t pos_c = 0, neg_c = 0, change_c = 1;
    run_a[0] = m0;
    for (j0 = m0 + 1; j0 < vs; j0 += 64) {
        const int count = vs - j0 < 64 ? (int)(vs - j0) : 64;
        const uint64_t all = count == 64 ? ~(uint64_t)0 : (((uint64_t)1 << count) - 1);
        steps_t b;
        uint64_t change, flip, brk;
        step_bits(x, y, j0, count, px, py, rx, ry, dmin2, thr, &b);
        if (b.ok != all) return 0;
        change = (b.side ^ ((b.side << 1) | side_c)) & all;
        flip = ~((change << 1) | change_c) &
               ((b.pos & ((b.neg << 1) | neg_c)) | (b.neg & ((b.pos << 1) | pos_c)));
        brk = (~(b.pos | b.neg) | change | flip) & all;
        while (brk) {
            const int i = lowest_bit(brk);
            const int64_t j = j0 + i;
            const int sure = (int)(((b.pos | b.neg) >> i) & 1) && !((change >> i) & 1);
            run_b[n_runs++] = j - 1;
            /* A turning point ends one run and starts the next. */
            run_a[n_runs] = sure ? j - 1 : j;
            brk &= brk - 1;
        }
        side_c = (b.side >> (count - 1)) & 1;
        pos_c = (b.pos >> (count - 1)) & 1;
        neg_c = (b.neg >> (count - 1)) & 1;
        change_c = (change >> (count - 1)) & 1;
    }
    run_b[n_runs++] = vs - 1;
    return n_runs;
}

/* The first grid step after k whose arc s0 + k h reaches `target` (grid arcs grow with k). */
static int64_t first_step_from(double s0, double h, double inv_h, double target, int64_t k)
{
    int64_t j = to_i64(ceil((target - s0) * inv_h));
    if (j <= k) j = k + 1;
    while (j - 1 > k && s0 + (double)(j - 1) * h >= target) --j;
    while (s0 + (double)j * h < target) ++j;
    return j;
}

/* The first grid step from k (at most k1 + 1) whose arc s0 + k h reaches `target`. */
static int64_t skip_steps(double s0, double h, double inv_h, double target, int64_t k,
                          int64_t k1)
{
    int i;
    /* Most skips are a few steps: test them; jump when many. */
    for (i = 0; i < 3; ++i, ++k)
        if (k > k1 || s0 + (double)k * h >= target) return k;
    return min_i64(first_step_from(s0, h, inv_h, target, k - 1), k1 + 1);
}

/* Clockwise- and counter-clockwise-most admissible samples of an arm about
 * the cut opposite r (ipan._ragged_extremes): first strict minimum and
 * maximum of the rank, vertex samples first, then grid samples.
 *
 * The rank is evaluated, as numpy does, only where it can decide.  Along
 * the vertex samples, psi is strictly monotone over a run of steps whose
 * cross product has a certain sign and whose samples stay on one side of r
 * (a step across the cut flips that side), so the extremes of psi are at
 * run ends.  Directions more than 1e-6 rad apart have ranks in that order:
 * with no sample within den <= 1e-9 |v| of the cut (else the hull test is
 * void), psi stays 4.5e-5 away from it, where the computed rank errs by
 * less than the equivalent of 2e-10 rad.  So the extremes are among the run
 * ends and the samples within 1e-6 rad of them (the candidates); a grid
 * sample on an edge between two other vertex samples of a run (plain ones)
 * lies between their directions and cannot be one.  Runs that reach
 * towards the cut keep all their samples as candidates.
 */
static void arm_extremes(const walk_t *w, const window_t *win, const arm_t *a, double rx,
                         double ry, scratch_t *sc, extremes_t *e)
{
    const int64_t p = a->pos, st = a->st, vs = a->vstar;
    const double *x = w->x, *y = w->y;
    const double px = x[p], py = y[p], dmin2 = win->dmin2;
    /* Step signs are certain far above the rounding of the cross product;
     * |v| <= d_max for every vertex sample (to rounding).  The products of
     * the certain orders must also stay clear of underflow and overflow. */
    const int fast = win->dmin2 > 1e-140 && win->dmax2 < 1e140;
    const double thr = fast ? 1.00001e-14 * win->dmax2 : INFINITY;
    int64_t m, k, n_runs = 0, n_cand = 0, n_plain = 0;
    int cut = 0, holes_inside = 0;
    extremes_t g = {INFINITY, -INFINITY, {0.0, 0.0}, {0.0, 0.0}, 0};
    e->t_lo = INFINITY;
    e->t_hi = -INFINITY;
    e->lo[0] = e->lo[1] = e->hi[0] = e->hi[1] = 0.0;
    for (m = st; m < vs; ++m) {
        double vx = x[m] - px, vy = y[m] - py;
        if (vx * vx + vy * vy >= dmin2) break;
    }
    if (m < vs) n_runs = runs_by_bits(x, y, m, vs, px, py, rx, ry, dmin2, thr, sc);
    if (m < vs && n_runs == 0) {
        /* An inadmissible sample inside the arm: a step-by-step loop that skips it. */
        int64_t *run_a = sc->run_a, *run_b = sc->run_b, prev = m;
        double pvx = x[m] - px, pvy = y[m] - py;
        int pside = rx * pvy - ry * pvx > 0, dir = 0;
        holes_inside = 1;
        run_a[0] = m;
        for (++m; m < vs; ++m) {
            double vx = x[m] - px, vy = y[m] - py;
            double d2 = vx * vx + vy * vy, cr;
            int step, side;
            if (!(d2 >= dmin2)) continue;
            side = rx * vy - ry * vx > 0;
            cr = pvx * vy - pvy * vx;
            step = (cr > thr) - (cr < -thr);
            if (step == 0 || side != pside || step == -dir) {
                run_b[n_runs++] = prev;
                /* A turning point ends one run and starts the next. */
                run_a[n_runs] = step != 0 && side == pside ? prev : m;
            }
            dir = side == pside ? step : 0;
            prev = m, pvx = vx, pvy = vy, pside = side;
        }
        run_b[n_runs++] = prev;
    }
    for (k = 0; k < n_runs; ++k) {
        const int64_t ra = sc->run_a[k], rb = sc->run_b[k];
        double ax = x[ra] - px, ay = y[ra] - py, a2 = ax * ax + ay * ay;
        double bx = x[rb] - px, by = y[rb] - py, b2 = bx * bx + by * by;
        int64_t j, hi_end = ra, lo_end = rb;
        if (near_cut(rx, ry, ax, ay, a2) || near_cut(rx, ry, bx, by, b2)) {
            /* psi lies between the ends' along a run: elsewhere it is clear of the cut. */
            for (j = ra; j <= rb; ++j) {
                double vx = x[j] - px, vy = y[j] - py, d2 = vx * vx + vy * vy;
                if (!(d2 >= dmin2)) continue;
                if (near_cut(rx, ry, vx, vy, d2)) cut |= on_cut(rx, ry, vx, vy, d2);
                if (n_cand == 0 || sc->cand[n_cand - 1] < j) sc->cand[n_cand++] = j;
            }
            continue;
        }
        /* The samples within 1e-6 rad of either end. */
        for (j = ra + 1; j < rb; ++j) {
            double vx = x[j] - px, vy = y[j] - py, d2 = vx * vx + vy * vy;
            double cr = ax * vy - ay * vx;
            if (!(d2 >= dmin2)) continue;
            if (cr * cr > 1e-12 * a2 * d2) break;
            hi_end = j;
        }
        for (j = rb - 1; j > hi_end; --j) {
            double vx = x[j] - px, vy = y[j] - py, d2 = vx * vx + vy * vy;
            double cr = vx * by - vy * bx;
            if (!(d2 >= dmin2)) continue;
            if (cr * cr > 1e-12 * d2 * b2) break;
            lo_end = j;
        }
        for (j = ra; j <= rb; ++j) {
            if (j > hi_end && j < lo_end) {
                if (!holes_inside && lo_end - 1 > hi_end + 1) {
                    sc->plain_a[n_plain] = hi_end + 1;
                    sc->plain_b[n_plain++] = lo_end - 1;
                }
                j = lo_end;
            }
            if (holes_inside) {
                double vx = x[j] - px, vy = y[j] - py;
                if (!(vx * vx + vy * vy >= dmin2)) continue;
            }
            if (n_cand == 0 || sc->cand[n_cand - 1] < j) sc->cand[n_cand++] = j;
        }
    }
    for (k = 0; k < n_cand; ++k) {
        double vx = x[sc->cand[k]] - px, vy = y[sc->cand[k]] - py;
        fold_rank(rx, ry, vx, vy, vx * vx + vy * vy, e);
    }
    if (win->h > 0) {
        const double *s = w->s, h = win->h, s0 = s[p];
        const int64_t top = w->total - 2;
        int64_t seg = max_i64(st - 1, p), q = 0;
        /* Distance never exceeds arc length: earlier steps are nearer than d_min
         * (the margin covers the rounding of the summed arc lengths). */
        k = skip_steps(s0, h, win->inv_h, s0 + win->d_min - arc_margin(w, win->d_min),
                       win->k0, a->k1);
        while (k <= a->k1) {
            double arc = s0 + (double)k * h, frac, vx, vy, d2;
            while (q < n_plain && arc >= s[sc->plain_b[q]]) ++q;
            if (q < n_plain && arc >= s[sc->plain_a[q]]) {
                /* On an edge between two plain samples: skip past them. */
                k = skip_steps(s0, h, win->inv_h, s[sc->plain_b[q]], k, a->k1);
                seg = sc->plain_b[q++];
                continue;
            }
            /* ipan._point_at: the last seg with s[seg] <= arc, in [0, total - 2]. */
            while (seg > 0 && s[seg] > arc) --seg;
            while (seg < top && s[seg + 1] <= arc) ++seg;
            frac = (arc - s[seg]) / (s[seg + 1] - s[seg]);
            vx = (x[seg] + frac * (x[seg + 1] - x[seg])) - px;
            vy = (y[seg] + frac * (y[seg + 1] - y[seg])) - py;
            d2 = vx * vx + vy * vy;
            ++k;
            if (!(d2 >= dmin2 && d2 <= win->dmax2)) continue;
            if (near_cut(rx, ry, vx, vy, d2)) cut |= on_cut(rx, ry, vx, vy, d2);
            fold_rank(rx, ry, vx, vy, d2, &g);
        }
    }
    e->on_cut = cut;
    /* Vertex samples precede grid samples: the grid wins strict improvements only. */
    if (g.t_lo < e->t_lo) e->t_lo = g.t_lo, e->lo[0] = g.lo[0], e->lo[1] = g.lo[1];
    if (g.t_hi > e->t_hi) e->t_hi = g.t_hi, e->hi[0] = g.hi[0], e->hi[1] = g.hi[1];
}

static int hull_cos(const walk_t *w, const window_t *win, const arm_t *f, const arm_t *b,
                    scratch_t *sc, double *cos_out)
{
    double fx, fy, bx, by, rx, ry, norm;
    extremes_t ef, eb;
    ref_dir(w, win, f, &fx, &fy);
    ref_dir(w, win, b, &bx, &by);
    rx = fx + bx;
    ry = fy + by;
    norm = hypot(rx, ry);
    if (norm < 1e-6) rx = -fy, ry = fx, norm = 1.0;
    rx /= norm;
    ry /= norm;
    arm_extremes(w, win, f, rx, ry, sc, &ef);
    arm_extremes(w, win, b, rx, ry, sc, &eb);
    /* Ranks are finite, so an arm has an admissible sample iff its minimum is finite. */
    if (!(ef.t_lo < INFINITY && eb.t_lo < INFINITY)) {
        *cos_out = NAN;
        return 1;
    }
    if (ef.on_cut || eb.on_cut || !(eb.t_lo > ef.t_hi || eb.t_hi < ef.t_lo)) return 0;
    /* Facing ends: forward max with backward min, forward min with backward max. */
    *cos_out = max_nan(cos_angle(ef.hi[0], ef.hi[1], eb.lo[0], eb.lo[1]),
                       cos_angle(ef.lo[0], ef.lo[1], eb.hi[0], eb.hi[1]));
    return 1;
}

static int reserve_samples(samples_t *buf, int64_t need)
{
    int64_t cap;
    void *p;
    if (need <= buf->cap) return 0;
    cap = max_i64(max_i64(need, 2 * buf->cap), 256);
    if (!(p = realloc(buf->v, (size_t)cap * sizeof(sample_t)))) return 1;
    buf->v = (sample_t *)p;
    if (!(p = realloc(buf->idx, (size_t)cap * sizeof(int64_t)))) return 1;
    buf->idx = (int64_t *)p;
    if (!(p = realloc(buf->tmp, (size_t)cap * sizeof(int64_t)))) return 1;
    buf->tmp = (int64_t *)p;
    if (!(p = realloc(buf->ends, (size_t)(cap + 1) * sizeof(int64_t)))) return 1;
    buf->ends = (int64_t *)p;
    buf->cap = cap;
    return 0;
}

static void add_sample(samples_t *buf, double vx, double vy, int side)
{
    sample_t *t = buf->v + buf->size;
    t->vx = vx;
    t->vy = vy;
    t->side = side;
    /* y = -0 on the negative x axis is atan2's -pi. */
    t->lower = vy < 0 || (vy == 0 && signbit(vy) && vx < 0);
    t->theta = buf->fast ? 0.0 : atan2(vy, vx);
    buf->idx[buf->size] = buf->size;
    ++buf->size;
}

/* Admissible samples of an arm relative to p (ipan._arm_samples), in arc
 * order, which keeps their directions in few monotone runs for the sort. */
static void collect_samples(const walk_t *w, const window_t *win, const arm_t *a, int side,
                            samples_t *buf)
{
    const int64_t p = a->pos;
    const double px = w->x[p], py = w->y[p], s0 = w->s[p], h = win->h;
    const int64_t k1 = h > 0 ? a->k1 : win->k0 - 1;
    int64_t m = a->st, k = win->k0, seg = max_i64(a->st - 1, p);
    while (m < a->vstar || k <= k1) {
        double arc = k <= k1 ? s0 + (double)k * h : 0.0;
        if (m < a->vstar && (k > k1 || w->s[m] <= arc)) {
            double vx = w->x[m] - px, vy = w->y[m] - py;
            if (vx * vx + vy * vy >= win->dmin2) add_sample(buf, vx, vy, side);
            ++m;
        } else {
            double gx, gy, vx, vy, d2;
            if (m > a->st && m < a->vstar) {
                /* s[m - 1] <= arc < s[m]: on edge (m - 1, m), as searchsorted finds. */
                const int64_t e = m - 1;
                double frac = (arc - w->s[e]) / (w->s[e + 1] - w->s[e]);
                gx = w->x[e] + frac * (w->x[e + 1] - w->x[e]);
                gy = w->y[e] + frac * (w->y[e + 1] - w->y[e]);
            } else {
                point_at(w, arc, &seg, &gx, &gy);
            }
            vx = gx - px;
            vy = gy - py;
            d2 = vx * vx + vy * vy;
            if (d2 >= win->dmin2 && d2 <= win->dmax2) add_sample(buf, vx, vy, side);
            ++k;
        }
    }
}

/* Whether the angle of (x, y) in [0, 2 pi) lies in its upper half [pi, 2 pi). */
static int lower_half(double x, double y) { return y < 0 || (y == 0 && x < 0); }

/* Whether direction a comes before direction b in atan2 order, [-pi, pi]. */
static int dir_before(const samples_t *buf, const sample_t *a, const sample_t *b)
{
    double cr;
    if (!buf->fast) return a->theta < b->theta;
    if (a->lower != b->lower) return a->lower;
    cr = a->vx * b->vy - a->vy * b->vx;
    if (cr != 0) return cr > 0;
    /* On one line through p: atan2 0 before pi in the upper half. */
    return !a->lower && a->vx > 0 && b->vx < 0;
}

/* Stable sort of buf->idx by direction: merges of natural runs (an arm's
 * samples mostly turn one way, so there are few). */
static void sort_samples(samples_t *buf)
{
    const sample_t *v = buf->v;
    int64_t *ix = buf->idx, *t = buf->tmp, *swap, *ends = buf->ends;
    const int64_t n = buf->size;
    int64_t i, runs = 0;
    /* Runs: ascending, or strictly descending and reversed (which keeps the sort stable). */
    for (i = 0; i < n;) {
        int64_t j = i + 1;
        if (j < n && dir_before(buf, &v[ix[j]], &v[ix[i]])) {
            int64_t lo = i, hi;
            while (j + 1 < n && dir_before(buf, &v[ix[j + 1]], &v[ix[j]])) ++j;
            for (hi = j; lo < hi; ++lo, --hi) {
                int64_t x = ix[lo];
                ix[lo] = ix[hi];
                ix[hi] = x;
            }
            ++j;
        }
        while (j < n && !dir_before(buf, &v[ix[j]], &v[ix[j - 1]])) ++j;
        ends[runs++] = j;
        i = j;
    }
    while (runs > 1) {
        int64_t r, out = 0, lo = 0;
        for (r = 0; r < runs; r += 2) {
            int64_t mid = ends[r], hi = r + 1 < runs ? ends[r + 1] : mid, a = lo, b = mid, o = lo;
            while (a < mid && b < hi) t[o++] = dir_before(buf, &v[ix[b]], &v[ix[a]]) ? ix[b++] : ix[a++];
            while (a < mid) t[o++] = ix[a++];
            while (b < hi) t[o++] = ix[b++];
            ends[out++] = hi;
            lo = hi;
        }
        runs = out;
        swap = ix, ix = t, t = swap;
    }
    if (ix != buf->idx) memcpy(buf->idx, ix, (size_t)n * sizeof(int64_t));
}

/* The counter-clockwise gap from u to v, as a vector (u . v, u x v) whose angle it is. */
typedef struct {
    double x, y, theta;
} gap_t;

static gap_t gap_of(const samples_t *buf, const sample_t *u, const sample_t *v, int wrap)
{
    gap_t g;
    g.x = u->vx * v->vx + u->vy * v->vy;
    g.y = u->vx * v->vy - u->vy * v->vx;
    g.theta = buf->fast ? 0.0 : (wrap ? v->theta + SM_TWO_PI - u->theta : v->theta - u->theta);
    return g;
}

static int gap_less(const samples_t *buf, const gap_t *a, const gap_t *b)
{
    int ha, hb;
    if (!buf->fast) return a->theta < b->theta;
    ha = lower_half(a->x, a->y), hb = lower_half(b->x, b->y);
    if (ha != hb) return ha < hb;
    return a->x * b->y - a->y * b->x > 0;
}

/* Smallest opening angle over all sample pairs (ipan._exact_alpha): the
 * closest pair of two sets of directions is adjacent in circular order.
 * Directions are ordered and gaps compared by cross products, which agree
 * with numpy's sorted arctan2 values but for directions within rounding of
 * each other; far from unit size, by atan2 as numpy. */
static int exact_cos(const walk_t *w, const window_t *win, const arm_t *f, const arm_t *b,
                     samples_t *buf, double *cos_out)
{
    int64_t count, i, best = -1, n_side[2] = {0, 0};
    int64_t need = (f->vstar - f->st) + (b->vstar - b->st);
    const sample_t *v;
    const int64_t *ix;
    gap_t g_best = {0.0, 0.0, 0.0};
    if (win->h > 0) need += max_i64(f->k1 - win->k0 + 1, 0) + max_i64(b->k1 - win->k0 + 1, 0);
    *cos_out = NAN;
    if (reserve_samples(buf, need)) return 1;
    buf->size = 0;
    buf->fast = win->dmin2 > 1e-70 && win->dmax2 < 1e70;
    collect_samples(w, win, f, 0, buf);
    collect_samples(w, win, b, 1, buf);
    count = buf->size;
    v = buf->v;
    for (i = 0; i < count; ++i) ++n_side[v[i].side];
    if (!n_side[0] || !n_side[1]) return 0;
    sort_samples(buf);
    ix = buf->idx;
    for (i = 0; i + 1 < count; ++i) {
        const sample_t *u = &v[ix[i]], *t = &v[ix[i + 1]];
        if (u->side != t->side) {
            gap_t g = gap_of(buf, u, t, 0);
            if (best < 0 || gap_less(buf, &g, &g_best)) best = i, g_best = g;
        }
    }
    /* The wrap-around gap wins only if strictly smaller (argmin takes the first). */
    {
        const sample_t *u = &v[ix[count - 1]], *t = &v[ix[0]];
        if (u->side != t->side) {
            gap_t g = gap_of(buf, u, t, 1);
            if (best < 0 || gap_less(buf, &g, &g_best)) {
                *cos_out = cos_angle(u->vx, u->vy, t->vx, t->vy);
                return 0;
            }
        }
    }
    if (best >= 0) {
        const sample_t *u = &v[ix[best]], *t = &v[ix[best + 1]];
        *cos_out = cos_angle(u->vx, u->vy, t->vx, t->vy);
    }
    return 0;
}

static int in_arc(double x, double lo, double width)
{
    return py_mod(x - lo, SM_TWO_PI) <= width + 1e-12;
}

/* Cosine of alpha at one vertex from its forward arm f and backward arm b (ipan._sharpness). */
static int vertex_cos(const walk_t *w, const window_t *win, const arm_t *f, const arm_t *b,
                      scratch_t *sc, samples_t *buf, double *cos_out)
{
    *cos_out = NAN;
    if (f->simple && b->simple) {
        double a1, a2, b1, b2, wa, wb, best;
        int overlap;
        if (!(f->nonempty && b->nonempty)) return 0;
        a1 = atan2(f->lo[1], f->lo[0]);
        a2 = atan2(f->hi[1], f->hi[0]);
        b1 = atan2(b->lo[1], b->lo[0]);
        b2 = atan2(b->hi[1], b->hi[0]);
        wa = py_mod(a2 - a1, SM_TWO_PI);
        wb = py_mod(b2 - b1, SM_TWO_PI);
        if (wa > SM_PI) wa = 0.0; /* both ends in one direction, up to rounding */
        if (wb > SM_PI) wb = 0.0;
        overlap = in_arc(b1, a1, wa) || in_arc(b2, a1, wa) || in_arc(a1, b1, wb);
        if (overlap) return exact_cos(w, win, f, b, buf, cos_out);
        best = -1.0;
        best = max_nan(best, cos_angle(f->lo[0], f->lo[1], b->lo[0], b->lo[1]));
        best = max_nan(best, cos_angle(f->lo[0], f->lo[1], b->hi[0], b->hi[1]));
        best = max_nan(best, cos_angle(f->hi[0], f->hi[1], b->lo[0], b->lo[1]));
        best = max_nan(best, cos_angle(f->hi[0], f->hi[1], b->hi[0], b->hi[1]));
        *cos_out = best;
        return 0;
    }
    if (hull_cos(w, win, f, b, sc, cos_out)) return 0;
    return exact_cos(w, win, f, b, buf, cos_out);
}

/* IPAN99 pass 1 on an (n, 2) polyline.
 *
 * cos_alpha[i]: cosine of the smallest opening angle at vertex i (NaN if an
 * arm has no admissible sample); runs[i], runs[n + i]: the number of
 * vertices after i, walking forward and backward, before the first vertex
 * beyond d_max (pass 2's neighbourhood).  Needs n >= 1 and 0 < d_min <=
 * d_max.  Returns 0, or 1 if memory ran out (outputs then undefined).
 */
SM_EXPORT int64_t sm_ipan_cos(const double *points, int64_t n, int64_t closed, double d_min,
                              double d_max, double *cos_alpha, int64_t *runs)
{
    walk_t w;
    window_t win;
    arm_t *arms;
    scratch_t sc;
    samples_t buf = {NULL, NULL, NULL, NULL, 0, 0, 0};
    int64_t r, i, i_min = 0, i_max = 0, i_end = 0, widest = 1;
    int failed = 0;
    if (n < 1) return 0;
    if (walk_make(&w, points, n, closed != 0)) return 1;
    arms = (arm_t *)malloc((size_t)(2 * n) * sizeof(arm_t));
    if (!arms) {
        walk_free(&w);
        return 1;
    }
    win.d_min = d_min;
    win.d_max = d_max;
    win.h = (d_max - d_min) / 6.0;
    win.inv_h = win.h > 0 ? 1.0 / win.h : 0.0;
    win.dmin2 = d_min * d_min;
    win.dmax2 = d_max * d_max;
    win.k0 = 1;
    if (win.h > 0) win.k0 = max_i64(1, to_i64(floor(d_min / win.h * (1.0 - 1e-12))));
    win.k_cap = win.h > 0 ? last_step_within(0.5 * w.length, win.h) : 0;
    for (r = 0; r < 2 * n; ++r) {
        arm_t *a = &arms[r];
        arm_make(&w, &win, r, &i_min, &i_max, &i_end, a);
        widest = max_i64(widest, max_i64(a->vstar - a->st, a->k1 - win.k0 + 1));
    }
    if (scratch_make(&sc, widest)) {
        free(arms);
        walk_free(&w);
        return 1;
    }
    for (i = 0; i < n && !failed; ++i) {
        /* The backward arm of vertex i is row 2n - 1 - i: vertex n - 1 - i of the reversal. */
        const arm_t *f = &arms[i], *b = &arms[2 * n - 1 - i];
        failed = vertex_cos(&w, &win, f, b, &sc, &buf, &cos_alpha[i]);
        runs[i] = f->vstar - (f->pos + 1);
        runs[n + i] = b->vstar - (b->pos + 1);
    }
    free(buf.v);
    free(buf.idx);
    free(buf.tmp);
    free(buf.ends);
    scratch_free(&sc);
    free(arms);
    walk_free(&w);
    return failed ? 1 : 0;
}

/* Whether candidate v is sharper than candidate c: (round(sigma), -index) is larger. */
static int sharper(const double *key, int64_t v, int64_t c)
{
    return key[v] > key[c] || (key[v] == key[c] && v < c);
}

/* IPAN99 pass 2 (ipan._suppress): keep the candidates (sigma not NaN) with no
 * sharper candidate among the runs[c] vertices after c and runs[n + c]
 * before it.  Writes the kept indices, ascending, to kept and their number
 * to n_kept.  Returns 0, or 1 if memory ran out.
 */
SM_EXPORT int64_t sm_ipan_suppress(int64_t n, int64_t closed, const double *sigma,
                                   const int64_t *runs, int64_t *kept, int64_t *n_kept)
{
    double *key;
    int64_t c, count = 0;
    *n_kept = 0;
    if (n < 1) return 0;
    key = (double *)malloc((size_t)n * sizeof(double));
    if (!key) return 1;
    for (c = 0; c < n; ++c) key[c] = sigma[c] == sigma[c] ? rint(sigma[c] / SM_TIE_RAD) : NAN;
    for (c = 0; c < n; ++c) {
        int64_t fwd = runs[c], bwd = runs[n + c], t, reach;
        int beaten = 0;
        if (key[c] != key[c]) continue;
        /* Outwards from c, alternating sides: a sharper neighbour is usually close. */
        reach = fwd > bwd ? fwd : bwd;
        for (t = 1; t <= reach && !beaten; ++t) {
            int64_t v;
            if (t <= fwd) {
                v = c + t;
                if (closed) v %= n;
                if (key[v] == key[v] && sharper(key, v, c)) beaten = 1;
            }
            if (t <= bwd && !beaten) {
                v = c - t;
                if (closed) v = ((v % n) + n) % n;
                if (key[v] == key[v] && sharper(key, v, c)) beaten = 1;
            }
        }
        if (!beaten) kept[count++] = c;
    }
    free(key);
    *n_kept = count;
    return 0;
}
