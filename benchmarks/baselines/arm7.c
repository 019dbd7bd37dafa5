/* The 7-DOF arm IK the conventional way (as IKAN does it), in plain C: law of cosines, the swivel circle,
 * rotation matrices, matrix-to-quaternion. Same inputs, outputs and conventions as
 * cgalab.kinematics.arm7.solve (CONVENTIONS.md, chapter 7), written independently of it.
 *
 * void arm7_solve(n, wrist[3n], swivel[n], d1, d2, shoulder[4n], elbow[4n], elbow_point[3n])
 */
#include <math.h>
#include <stddef.h>

static void normalize(double v[3]) {
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= l; v[1] /= l; v[2] /= l;
}

static void cross(const double a[3], const double b[3], double out[3]) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* (w, x, y, z) with w >= 0 of the rotation matrix with columns ex, ey, ez (Shepperd's method). */
static void matrix_to_quaternion(const double ex[3], const double ey[3], const double ez[3], double q[4]) {
    double m[3][3] = {{ex[0], ey[0], ez[0]}, {ex[1], ey[1], ez[1]}, {ex[2], ey[2], ez[2]}};
    double t = m[0][0] + m[1][1] + m[2][2];
    double c[4][4] = {
        {1 + t, m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]},
        {m[2][1] - m[1][2], 1 + 2 * m[0][0] - t, m[0][1] + m[1][0], m[0][2] + m[2][0]},
        {m[0][2] - m[2][0], m[0][1] + m[1][0], 1 + 2 * m[1][1] - t, m[1][2] + m[2][1]},
        {m[1][0] - m[0][1], m[0][2] + m[2][0], m[1][2] + m[2][1], 1 + 2 * m[2][2] - t},
    };
    double keys[4] = {t, m[0][0], m[1][1], m[2][2]};
    int best = 0;
    for (int k = 1; k < 4; k++) if (keys[k] > keys[best]) best = k;
    double l = sqrt(c[best][0] * c[best][0] + c[best][1] * c[best][1] + c[best][2] * c[best][2] +
                    c[best][3] * c[best][3]);
    double s = (c[best][0] < 0 ? -1.0 : 1.0) / l;
    for (int k = 0; k < 4; k++) q[k] = c[best][k] * s;
}

void arm7_solve(size_t n, const double *wrist, const double *swivel, double d1, double d2,
                double *shoulder, double *elbow, double *elbow_point) {
    for (size_t i = 0; i < n; i++) {
        const double *w = wrist + 3 * i;
        double r = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        double u[3] = {w[0] / r, w[1] / r, w[2] / r};
        double along = (d1 * d1 - d2 * d2 + r * r) / (2 * r);
        double rho2 = d1 * d1 - along * along;
        double rho = rho2 > 0 ? sqrt(rho2) : 0.0;
        double a[3] = {-u[0] * u[2], -u[1] * u[2], 1.0 - u[2] * u[2]};  /* e3 projected off u */
        if (sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) <= 1e-9) {    /* on the e3 axis: use e1 */
            a[0] = 1.0 - u[0] * u[0]; a[1] = -u[1] * u[0]; a[2] = -u[2] * u[0];
        }
        normalize(a);
        double b[3];
        cross(u, a, b);
        double cp = cos(swivel[i]), sp = sin(swivel[i]);
        double *e = elbow_point + 3 * i;
        for (int k = 0; k < 3; k++) e[k] = u[k] * along + rho * (cp * a[k] + sp * b[k]);
        /* the elbow bend by the law of cosines, a rotation about -x */
        double c4 = (r * r - d1 * d1 - d2 * d2) / (2 * d1 * d2);
        c4 = c4 > 1 ? 1 : (c4 < -1 ? -1 : c4);
        double half = acos(c4) / 2;
        double *qe = elbow + 4 * i;
        qe[0] = cos(half); qe[1] = -sin(half); qe[2] = 0.0; qe[3] = 0.0;
        /* the shoulder frame: z along the upper arm, y leaning towards the forearm */
        double ez[3] = {e[0] / d1, e[1] / d1, e[2] / d1};
        double f[3] = {(w[0] - e[0]) / d2, (w[1] - e[1]) / d2, (w[2] - e[2]) / d2};
        double dot = f[0] * ez[0] + f[1] * ez[1] + f[2] * ez[2];
        double ey[3] = {f[0] - dot * ez[0], f[1] - dot * ez[1], f[2] - dot * ez[2]};
        normalize(ey);
        double ex[3];
        cross(ey, ez, ex);
        matrix_to_quaternion(ex, ey, ez, shoulder + 4 * i);
    }
}
