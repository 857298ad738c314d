/* Per-frame evaluation of the intrinsic feature interpolation, similarity closing
 * (twin of interpolate.intrinsic.FeatureInterpolator._reconstruct).
 *
 * For every time t and every feature: blend the edge lengths and directions,
 * sum the edges to the feature's intrinsic end point, map it onto the frame
 * edge by the similarity about the feature's start (blended into spreading the
 * end-point error along the arc where the chord is short), and walk the
 * mapped edges from the frame vertex.  One pass per frame, no (T, E)
 * temporaries: the numpy path needs a dozen passes over such arrays.
 *
 * Unlike the numpy path's single running sum over all features, each feature
 * starts exactly on its frame vertex, so the contour passes through the frame
 * vertices bit for bit.  Otherwise the arithmetic is the numpy path's, in a
 * different summation order: results agree to rounding (about 1e-15 of the
 * contour size), not bit for bit.
 *
 * Optionally the twice signed area and first area moments of each frame (the
 * size correction's input, interpolate.size.area_moments) are summed while
 * the frame is still in cache.
 */
#include <math.h>

#include "kernels.h"

#define LOOP_REL 1e-6        /* intrinsic._LOOP_REL */
#define BLEND_LO 0.1         /* intrinsic._BLEND_CHORD_REL */
#define BLEND_HI 0.3
#define ROTATION_BLOCK 32    /* frame._ROTATION_BLOCK: rows per directly evaluated direction */

enum { AXIS_FIXED = 1, DEGENERATE = 2 };

/* dims: n, k, n_feat, n_edges, a0, closed, n_t, grid (1: t evenly spaced, step_rot
 *       holds exp(i h dbeta)), want_areas.
 * feat (7, F) int64: starts, counts, ia, ib, axis_i, axis_j, flags.
 * feat_f (2, F): arc1, darc.
 * edge (6, E): L1, dL, beta1, dbeta, inc1, dinc.
 * step_rot (E, 2); t (T,); frames (T, K, 2).
 * out (T, N, 2), ends (T, F, 2), areas (T, 3): twice area, moment x, moment y.
 * scratch: 4 E doubles. */
SM_EXPORT int64_t sm_feature_frames(const int64_t *dims, const int64_t *feat, const double *feat_f,
                                    const double *edge, const double *step_rot, const double *t,
                                    const double *frames, double *out, double *ends, double *areas,
                                    double *scratch);

/* Complex a / b, Smith's algorithm (numpy's complex division). */
static void cdiv(double ar, double ai, double br, double bi, double *qr, double *qi)
{
    double abs_br = fabs(br), abs_bi = fabs(bi);
    if (abs_br >= abs_bi) {
        if (abs_br == 0.0 && abs_bi == 0.0) {
            *qr = ar / abs_br;
            *qi = ai / abs_bi;
        } else {
            double rat = bi / br, scl = 1.0 / (br + bi * rat);
            *qr = (ar + ai * rat) * scl;
            *qi = (ai - ar * rat) * scl;
        }
    } else {
        double rat = br / bi, scl = 1.0 / (bi + br * rat);
        *qr = (ar * rat + ai) * scl;
        *qi = (ai * rat - ar) * scl;
    }
}

static double smoothstep_weight(double chord_rel)
{
    double x = (chord_rel - BLEND_LO) / (BLEND_HI - BLEND_LO);
    x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
    return x * x * (3.0 - 2.0 * x);
}

/* Twice the signed area and the first moments of one closed frame (size.area_moments). */
static void frame_moments(const double *p, int64_t n, double *res)
{
    double twice = 0.0, mx = 0.0, my = 0.0;
    for (int64_t i = 0; i < n; ++i) {
        const double *q = p + 2 * (i + 1 < n ? i + 1 : 0);
        double c = p[2 * i] * q[1] - q[0] * p[2 * i + 1];
        twice += c;
        mx += c * (p[2 * i] + q[0]);
        my += c * (p[2 * i + 1] + q[1]);
    }
    res[0] = twice;
    res[1] = mx;
    res[2] = my;
}

SM_EXPORT int64_t sm_feature_frames(const int64_t *dims, const int64_t *feat, const double *feat_f,
                                    const double *edge, const double *step_rot, const double *t,
                                    const double *frames, double *out, double *ends, double *areas,
                                    double *scratch)
{
    const int64_t n = dims[0], k = dims[1], n_feat = dims[2], n_edges = dims[3], a0 = dims[4];
    const int closed = dims[5] != 0, grid = dims[7] != 0, want_areas = dims[8] != 0;
    const int64_t n_t = dims[6];
    const int64_t *starts = feat, *counts = feat + n_feat, *ia = feat + 2 * n_feat,
                  *ib = feat + 3 * n_feat, *axis_i = feat + 4 * n_feat, *axis_j = feat + 5 * n_feat,
                  *flags = feat + 6 * n_feat;
    const double *arc1 = feat_f, *darc = feat_f + n_feat;
    const double *L1 = edge, *dL = edge + n_edges, *beta1 = edge + 2 * n_edges,
                 *dbeta = edge + 3 * n_edges, *inc1 = edge + 4 * n_edges, *dinc = edge + 5 * n_edges;
    double *dir = scratch, *vec = scratch + 2 * n_edges;

    if (n < 2 || k < 1 || n_feat < 1 || n_edges != (closed ? n : n - 1) || a0 < 0 || a0 >= n)
        return 1;
    for (int64_t f = 0; f < n_feat; ++f) {
        if (counts[f] < 1 || starts[f] < 0 || starts[f] + counts[f] > n_edges) return 1;
        if (ia[f] < 0 || ia[f] >= k || ib[f] < 0 || ib[f] >= k) return 1;
        if (axis_i[f] < 0 || axis_i[f] >= k || axis_j[f] < 0 || axis_j[f] >= k) return 1;
    }

    for (int64_t r = 0; r < n_t; ++r) {
        const double tr = t[r];
        const double *fr = frames + 2 * k * r;
        double *o = out + 2 * n * r, *en = ends + 2 * n_feat * r;
        if (!grid || r % ROTATION_BLOCK == 0) {
            for (int64_t e = 0; e < n_edges; ++e) {
                double a = beta1[e] + tr * dbeta[e];
                dir[2 * e] = cos(a);
                dir[2 * e + 1] = sin(a);
            }
        } else {
            for (int64_t e = 0; e < n_edges; ++e) {
                double x = dir[2 * e], y = dir[2 * e + 1];
                double wx = step_rot[2 * e], wy = step_rot[2 * e + 1];
                dir[2 * e] = x * wx - y * wy;
                dir[2 * e + 1] = x * wy + y * wx;
            }
        }
        for (int64_t f = 0; f < n_feat; ++f) {
            const int64_t s0 = starts[f], c = counts[f];
            const double vax = fr[2 * ia[f]], vay = fr[2 * ia[f] + 1];
            double ux = 1.0, uy = 0.0;
            if (!(flags[f] & AXIS_FIXED)) {
                double dx = fr[2 * axis_j[f]] - fr[2 * axis_i[f]];
                double dy = fr[2 * axis_j[f] + 1] - fr[2 * axis_i[f] + 1];
                double mag = hypot(dx, dy);
                if (mag > 0.0) {
                    ux = dx / mag;
                    uy = dy / mag;
                }
            }
            /* The frame edge in the feature's local frame: conj(axis) (v_b - v_a). */
            const double cx = fr[2 * ib[f]] - vax, cy = fr[2 * ib[f] + 1] - vay;
            const double gx = ux * cx + uy * cy, gy = ux * cy - uy * cx;
            const double arc = arc1[f] + tr * darc[f];
            double endx = 0.0, endy = 0.0;
            for (int64_t e = s0; e < s0 + c; ++e) {
                double len = tr * dL[e] + L1[e];
                double ex = dir[2 * e] * len, ey = dir[2 * e + 1] * len;
                vec[2 * e] = ex;
                vec[2 * e + 1] = ey;
                endx += ex;
                endy += ey;
            }
            const double abs_end = hypot(endx, endy);
            const int additive = (flags[f] & DEGENERATE) || abs_end <= LOOP_REL * arc;
            double w = 0.0, rx = 1.0, ry = 0.0;
            if (!additive) {
                cdiv(gx, gy, endx, endy, &rx, &ry);
                w = smoothstep_weight(abs_end / (arc > 1e-300 ? arc : 1e-300));
            }
            /* scale = w ratio + (1 - w), shift = (1 - w) (target - end); both in the local frame. */
            const double sx = w * rx + (1.0 - w), sy = w * ry;
            const double hx = (1.0 - w) * (gx - endx), hy = (1.0 - w) * (gy - endy);
            const double mx = ux * sx - uy * sy, my = ux * sy + uy * sx; /* axis * scale */
            const double px = ux * hx - uy * hy, py = ux * hy + uy * hx; /* axis * shift */
            const int spread = w < 1.0;
            int64_t v = closed ? (a0 + s0) % n : s0;
            double x = vax, y = vay;
            o[2 * v] = x;
            o[2 * v + 1] = y;
            for (int64_t e = s0; e < s0 + c; ++e) {
                double ex = vec[2 * e], ey = vec[2 * e + 1];
                double qx = ex * mx - ey * my, qy = ex * my + ey * mx;
                if (spread) {
                    double inc = inc1[e] + tr * dinc[e];
                    qx += px * inc;
                    qy += py * inc;
                }
                x += qx;
                y += qy;
                if (e + 1 < s0 + c) {
                    v = v + 1 < n ? v + 1 : 0;
                    o[2 * v] = x;
                    o[2 * v + 1] = y;
                }
            }
            /* Reconstructed end: v_a + axis (scale end + shift). */
            const double zx = sx * endx - sy * endy + hx, zy = sx * endy + sy * endx + hy;
            en[2 * f] = vax + (ux * zx - uy * zy);
            en[2 * f + 1] = vay + (ux * zy + uy * zx);
        }
        if (!closed) {
            o[2 * (n - 1)] = fr[2 * (k - 1)];
            o[2 * (n - 1) + 1] = fr[2 * (k - 1) + 1];
        }
        if (want_areas) frame_moments(o, n, areas + 3 * r);
    }
    return 0;
}
