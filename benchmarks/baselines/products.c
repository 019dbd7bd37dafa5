/* Hand-written C products of the 5D conformal algebra for the single-operation benchmark.
 *
 * gp_full: the geometric product of two full multivectors (32 coefficients each) the way a hand-written
 * library does it: blades as bitmasks on an orthogonal basis e1 e2 e3 e+ e- (e+^2 = 1, e-^2 = -1), a sign
 * table built once, and the double loop over the 32 x 32 pairs (k = i ^ j).
 * outer_points: P ^ Q of two conformal points (5 coefficients each) written out, 10 coefficients.
 */
#include <stddef.h>

static double sign_table[32][32];
static int table_ready = 0;

static void build_table(void) {
    for (int a = 0; a < 32; a++)
        for (int b = 0; b < 32; b++) {
            int swaps = 0;
            for (int x = a >> 1; x; x >>= 1) swaps += __builtin_popcount(x & b);
            double s = (swaps & 1) ? -1.0 : 1.0;
            if ((a & b) & 16) s = -s;  /* e-^2 = -1 */
            sign_table[a][b] = s;
        }
    table_ready = 1;
}

void gp_full(size_t n, const double *restrict a, const double *restrict b, double *restrict out) {
    if (!table_ready) build_table();
    for (size_t i = 0; i < n; i++) {
        const double *x = a + 32 * i, *y = b + 32 * i;
        double r[32] = {0};
        for (int p = 0; p < 32; p++)
            for (int q = 0; q < 32; q++) r[p ^ q] += sign_table[p][q] * x[p] * y[q];
        for (int k = 0; k < 32; k++) out[32 * i + k] = r[k];
    }
}

void outer_points(size_t n, const double *restrict p, const double *restrict q, double *restrict out) {
    for (size_t i = 0; i < n; i++) {
        const double *x = p + 5 * i, *y = q + 5 * i;
        double *o = out + 10 * i;
        int k = 0;
        for (int s = 0; s < 5; s++)
            for (int t = s + 1; t < 5; t++) o[k++] = x[s] * y[t] - x[t] * y[s];
    }
}
