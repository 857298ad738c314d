/* Proportional chord-length alignment (twin of correspond.align.align_vertices). */
#include <math.h>
#include <stdlib.h>

#include "kernels.h"

#define MERGE_TOL 1e-9

/* Walk order, chord-length parameter g = k + u of each vertex (``_feature_params``).
 * Writes ``count`` entries of g and of the vertex index; closed walks end
 * with the closing copy of the first anchor.  Returns 0, or 1 if the anchors
 * are not increasing along the walk. */
static int feature_params(const double *pts, int64_t n, const int64_t *anchor, int64_t n_pairs,
                          int closed, double *g, int64_t *vert, double *s, int64_t *pos) {
    const int64_t count = closed ? n + 1 : n;
    const int64_t n_pos = closed ? n_pairs + 1 : n_pairs;
    const int64_t a0 = anchor[0];
    for (int64_t k = 0; k < n_pairs; ++k) pos[k] = closed ? (((anchor[k] - a0) % n) + n) % n : anchor[k];
    if (closed) pos[n_pairs] = n;
    if (pos[0] != 0 || pos[n_pos - 1] != count - 1) return 1;
    for (int64_t k = 1; k < n_pos; ++k)
        if (pos[k] <= pos[k - 1]) return 1;
    s[0] = 0.0;
    for (int64_t i = 0; i < count; ++i) {
        vert[i] = closed ? (a0 + i) % n : i;
        if (i > 0) {
            const double *p = pts + 2 * vert[i - 1], *q = pts + 2 * vert[i];
            s[i] = s[i - 1] + hypot(q[0] - p[0], q[1] - p[1]);
        }
    }
    int64_t k = 0;
    for (int64_t i = 0; i < count; ++i) {
        while (k < n_pos - 2 && pos[k + 1] <= i) ++k;
        const double span = s[pos[k + 1]] - s[pos[k]];
        const double u = span > 0.0 ? (s[i] - s[pos[k]]) / span : 0.0;
        g[i] = (double)k + u;
    }
    for (int64_t k2 = 0; k2 < n_pos; ++k2) g[pos[k2]] = (double)k2;
    for (int64_t i = 1; i < count; ++i)
        if (g[i] < g[i - 1]) return 1;
    return 0;
}

/* np.interp(x, xp, fp) for one coordinate, with ``*j`` the running bracket (x non-decreasing). */
static double interp_at(double x, const double *xp, const double *fp, int64_t len, int64_t *j) {
    if (x > xp[len - 1]) return fp[len - 1];
    if (x < xp[0]) return fp[0];
    if (x == xp[len - 1]) return fp[len - 1];
    while (*j + 1 < len && xp[*j + 1] <= x) ++*j;
    const int64_t i = *j;
    if (i == len - 1) return fp[i];
    if (xp[i] == x) return fp[i];
    const double slope = (fp[i + 1] - fp[i]) / (xp[i + 1] - xp[i]);
    double r = slope * (x - xp[i]) + fp[i];
    if (isnan(r)) {
        r = slope * (x - xp[i + 1]) + fp[i + 1];
        if (isnan(r) && fp[i] == fp[i + 1]) r = fp[i];
    }
    return r;
}

/* Aligned contours of at most n1 + n2 vertices and each one's parameter g.
 * Returns their count M, -1 if the pairs do not run along both contours in
 * order (the caller then takes the numpy path), -2 if memory ran out. */
SM_EXPORT int64_t sm_align_vertices(const double *src, int64_t n1, const double *tgt, int64_t n2,
                                    const int64_t *pairs, int64_t n_pairs, int32_t closed,
                                    double *out1, double *out2, int64_t *src_vertex,
                                    int64_t *tgt_vertex, double *g_out) {
    /* Walk lengths: closed walks carry the closing copy of the first anchor, which is
     * a knot (g = K) but not a vertex to merge. */
    const int64_t c1 = closed ? n1 + 1 : n1, c2 = closed ? n2 + 1 : n2;
    double *buf = malloc(sizeof(double) * (size_t)(4 * c1 + 4 * c2));
    int64_t *ibuf = malloc(sizeof(int64_t) * (size_t)(c1 + c2 + 4 * (n_pairs + 1)));
    int64_t m = -2;
    if (!buf || !ibuf) goto done;
    m = -1;
    if (n_pairs < (closed ? 1 : 2) || n1 < 1 || n2 < 1) goto done;
    for (int64_t k = 0; k < n_pairs; ++k)
        if (pairs[2 * k] < 0 || pairs[2 * k] >= n1 || pairs[2 * k + 1] < 0 || pairs[2 * k + 1] >= n2)
            goto done;
    double *g1 = buf, *x1 = g1 + c1, *y1 = x1 + c1, *s1 = y1 + c1;
    double *g2 = s1 + c1, *x2 = g2 + c2, *y2 = x2 + c2, *s2 = y2 + c2;
    int64_t *v1 = ibuf, *v2 = v1 + c1, *pos1 = v2 + c2, *pos2 = pos1 + n_pairs + 1;
    int64_t *a1 = pos2 + n_pairs + 1, *a2 = a1 + n_pairs + 1;
    for (int64_t k = 0; k < n_pairs; ++k) {
        a1[k] = pairs[2 * k];
        a2[k] = pairs[2 * k + 1];
    }
    m = -1;
    if (feature_params(src, n1, a1, n_pairs, closed, g1, v1, s1, pos1) ||
        feature_params(tgt, n2, a2, n_pairs, closed, g2, v2, s2, pos2))
        goto done;
    for (int64_t i = 0; i < c1; ++i) {
        x1[i] = src[2 * v1[i]];
        y1[i] = src[2 * v1[i] + 1];
    }
    for (int64_t i = 0; i < c2; ++i) {
        x2[i] = tgt[2 * v2[i]];
        y2[i] = tgt[2 * v2[i] + 1];
    }
    /* Merge by (g, side), source first on ties; a parameter within MERGE_TOL of the
     * one before joins its group, whose parameter is its first member's. */
    int64_t i = 0, j = 0;
    double last = 0.0;
    m = 0;
    while (i < n1 || j < n2) {
        const int from_src = j >= n2 || (i < n1 && g1[i] <= g2[j]);
        const double g = from_src ? g1[i] : g2[j];
        if (m == 0 || g - last > MERGE_TOL) {
            src_vertex[m] = -1;
            tgt_vertex[m] = -1;
            g_out[m] = g;
            ++m;
        }
        last = g;
        if (from_src)
            src_vertex[m - 1] = v1[i++];
        else
            tgt_vertex[m - 1] = v2[j++];
    }
    /* Original vertices exactly, not up to the merge tolerance; the others on the
     * contour at their parameter (g_out does not decrease: the cursors only advance). */
    int64_t jx1 = 0, jy1 = 0, jx2 = 0, jy2 = 0;
    for (int64_t r = 0; r < m; ++r) {
        if (src_vertex[r] >= 0) {
            out1[2 * r] = src[2 * src_vertex[r]];
            out1[2 * r + 1] = src[2 * src_vertex[r] + 1];
        } else {
            out1[2 * r] = interp_at(g_out[r], g1, x1, c1, &jx1);
            out1[2 * r + 1] = interp_at(g_out[r], g1, y1, c1, &jy1);
        }
        if (tgt_vertex[r] >= 0) {
            out2[2 * r] = tgt[2 * tgt_vertex[r]];
            out2[2 * r + 1] = tgt[2 * tgt_vertex[r] + 1];
        } else {
            out2[2 * r] = interp_at(g_out[r], g2, x2, c2, &jx2);
            out2[2 * r + 1] = interp_at(g_out[r], g2, y2, c2, &jy2);
        }
    }
done:
    free(buf);
    free(ibuf);
    return m;
}
