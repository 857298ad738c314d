/* Where the edges of polylines meet (twin of intersect._Edges.meetings over the sweep's pairs). */
#include "kernels.h"

#include <math.h>

/* np.sign of the orientation product, NaN kept. */
static double orientation(double px, double py, double qx, double qy, double rx, double ry) {
    const double v = (qx - px) * (ry - py) - (qy - py) * (rx - px);
    if (v != v) return v;
    return (double)((v > 0.0) - (v < 0.0));
}

/* np.minimum / np.maximum: NaN in, NaN out. */
static double np_min(double a, double b) { return (a != a || b != b) ? NAN : (a < b ? a : b); }
static double np_max(double a, double b) { return (a != a || b != b) ? NAN : (a > b ? a : b); }

static int on_box(const double *lo, const double *hi, int64_t k, double x, double y) {
    return lo[2 * k] <= x && x <= hi[2 * k] && lo[2 * k + 1] <= y && y <= hi[2 * k + 1];
}

/* The edges (a[e] -> b[e], boxes lo/hi, next edge nxt[e] or -1) sorted by the sweep: order[k]
 * pairs with order[k + 1 .. k + count[k]].  With `filter`, pairs that do not have at most
 * `within` of the polyline between them (start/step per edge, `total` its length, INFINITY if
 * open; NaN compares as numpy does) are skipped; neighbours always are.  Every pair that meets
 * is written as (i, j, point, overlap) while fewer than `cap` are; returns how many meet. */
SM_EXPORT int64_t sm_edge_meetings(const double *a, const double *b, const double *lo, const double *hi,
                                   const int64_t *nxt, const int64_t *order, const int64_t *count, int64_t m,
                                   int32_t filter, const double *start, const double *step, double total,
                                   double within, int64_t cap, int64_t *out_i, int64_t *out_j,
                                   double *out_point, uint8_t *out_overlap) {
    int64_t hits = 0;
    for (int64_t k = 0; k < m; ++k) {
        const int64_t i = order[k];
        for (int64_t q = k + 1; q <= k + count[k]; ++q) {
            const int64_t j = order[q];
            if (nxt[i] == j || nxt[j] == i) continue;
            if (!(lo[2 * i] <= hi[2 * j] && lo[2 * j] <= hi[2 * i] && lo[2 * i + 1] <= hi[2 * j + 1] &&
                  lo[2 * j + 1] <= hi[2 * i + 1]))
                continue;
            if (filter) {
                const int64_t l = i < j ? i : j, h = i < j ? j : i;
                const double inner = start[h] - start[l] - step[l];
                const double outer = total - (start[h] + step[h] - start[l]);
                if (!(np_min(inner, outer) <= within)) continue;
            }
            const double aix = a[2 * i], aiy = a[2 * i + 1], bix = b[2 * i], biy = b[2 * i + 1];
            const double ajx = a[2 * j], ajy = a[2 * j + 1], bjx = b[2 * j], bjy = b[2 * j + 1];
            const double d1 = orientation(ajx, ajy, bjx, bjy, aix, aiy);
            const double d2 = orientation(ajx, ajy, bjx, bjy, bix, biy);
            const double d3 = orientation(aix, aiy, bix, biy, ajx, ajy);
            const double d4 = orientation(aix, aiy, bix, biy, bjx, bjy);
            const int proper = (d1 * d2 < 0.0) && (d3 * d4 < 0.0);
            const int t_ai = d1 == 0.0 && on_box(lo, hi, j, aix, aiy);
            const int t_bi = d2 == 0.0 && on_box(lo, hi, j, bix, biy);
            const int t_aj = d3 == 0.0 && on_box(lo, hi, i, ajx, ajy);
            const int t_bj = d4 == 0.0 && on_box(lo, hi, i, bjx, bjy);
            if (!(proper || t_ai || t_bi || t_aj || t_bj)) continue;
            if (hits < cap) {
                const double eix = bix - aix, eiy = biy - aiy, ejx = bjx - ajx, ejy = bjy - ajy;
                int overlap = 0;
                if (d1 == 0.0 && d2 == 0.0) {
                    const double length2 = eix * eix + eiy * eiy;
                    const double s1 = ((ajx - aix) * eix + (ajy - aiy) * eiy) / length2;
                    const double s2 = ((bjx - aix) * eix + (bjy - aiy) * eiy) / length2;
                    overlap = np_max(np_min(s1, s2), 0.0) < np_min(np_max(s1, s2), 1.0);
                }
                const double denom = eix * ejy - eiy * ejx;
                const double wx = ajx - aix, wy = ajy - aiy;
                double t = (wx * ejy - wy * ejx) / denom;
                t = (t != t) ? 0.0 : (t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t));
                double px = aix + t * eix, py = aiy + t * eiy;
                if (!proper) { /* touching: the touching vertex itself */
                    if (t_ai) px = aix, py = aiy;
                    else if (t_bi) px = bix, py = biy;
                    else if (t_aj) px = ajx, py = ajy;
                    else if (t_bj) px = bjx, py = bjy;
                }
                out_i[hits] = i;
                out_j[hits] = j;
                out_point[2 * hits] = px;
                out_point[2 * hits + 1] = py;
                out_overlap[hits] = (uint8_t)overlap;
            }
            ++hits;
        }
    }
    return hits;
}
