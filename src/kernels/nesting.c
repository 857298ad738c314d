/* Crossing-number point-in-polygon test (twin of nesting._crossings_odd). */
#include "kernels.h"

/* inside[k] = 1 if a rightward ray from (px[k], py[k]) crosses an odd number
 * of the edges (x0[e], y0[e]) -> (x1[e], y1[e]).  The same arithmetic as the
 * numpy path, so both give the same answer for points on an edge. */
SM_EXPORT void sm_crossings_odd(const double *px, const double *py, int64_t m, const double *x0,
                                const double *y0, const double *x1, const double *y1, int64_t n,
                                uint8_t *inside) {
    for (int64_t k = 0; k < m; ++k) {
        const double x = px[k], y = py[k];
        int64_t count = 0;
        for (int64_t e = 0; e < n; ++e) {
            if ((y0[e] > y) != (y1[e] > y)) {
                const double dy = (y1[e] == y0[e]) ? 1.0 : (y1[e] - y0[e]);
                const double slope = (x1[e] - x0[e]) / dy;
                if (x < x0[e] + (y - y0[e]) * slope) ++count;
            }
        }
        inside[k] = (uint8_t)(count & 1);
    }
}

/* The same test against the closed ring ``ring`` (n x 2, edge e from vertex e to
 * e + 1 mod n), reading the vertices in place. */
SM_EXPORT void sm_points_in_ring(const double *pts, int64_t m, const double *ring, int64_t n,
                                 uint8_t *inside) {
    for (int64_t k = 0; k < m; ++k) {
        const double x = pts[2 * k], y = pts[2 * k + 1];
        int64_t count = 0;
        for (int64_t e = 0; e < n; ++e) {
            const double *a = ring + 2 * e, *b = ring + 2 * (e + 1 == n ? 0 : e + 1);
            if ((a[1] > y) != (b[1] > y)) {
                const double dy = (b[1] == a[1]) ? 1.0 : (b[1] - a[1]);
                const double slope = (b[0] - a[0]) / dy;
                if (x < a[0] + (y - a[1]) * slope) ++count;
            }
        }
        inside[k] = (uint8_t)(count & 1);
    }
}
