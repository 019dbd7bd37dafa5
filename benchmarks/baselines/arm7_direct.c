/* The 7-DOF arm IK the conventional way, hand-optimised: the same geometry as arm7.c (law of cosines, the
 * swivel circle, the shoulder frame z along the upper arm and y towards the forearm), but the quaternions
 * are built directly (shortest arc e3 -> upper arm, then a turn about the local z axis, trig-free half
 * angles) instead of through a rotation matrix. Same inputs, outputs and conventions as arm7.c.
 *
 * void arm7_solve_direct(n, wrist[3n], swivel[n], d1, d2, shoulder[4n], elbow[4n], elbow_point[3n])
 */
#include <math.h>
#include <stddef.h>

void arm7_solve_direct(size_t n, const double *wrist, const double *swivel, double d1, double d2,
                       double *shoulder, double *elbow, double *elbow_point) {
    const double inv_d1 = 1.0 / d1, inv_d2 = 1.0 / d2, inv_2d1d2 = 0.5 * inv_d1 * inv_d2;
    for (size_t i = 0; i < n; i++) {
        const double *w = wrist + 3 * i;
        const double r2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        const double inv_r = 1.0 / sqrt(r2);
        const double u0 = w[0] * inv_r, u1 = w[1] * inv_r, u2 = w[2] * inv_r;
        const double along = 0.5 * (d1 * d1 - d2 * d2 + r2) * inv_r;
        const double rho2 = d1 * d1 - along * along;
        const double rho = rho2 > 0 ? sqrt(rho2) : 0.0;
        double a0 = -u0 * u2, a1 = -u1 * u2, a2 = 1.0 - u2 * u2;  /* e3 projected off u */
        double a2sum = a0 * a0 + a1 * a1 + a2 * a2;
        if (a2sum <= 1e-18) { a0 = 1.0 - u0 * u0; a1 = -u1 * u0; a2 = -u2 * u0; a2sum = a0 * a0 + a1 * a1 + a2 * a2; }
        const double inv_a = 1.0 / sqrt(a2sum);
        a0 *= inv_a; a1 *= inv_a; a2 *= inv_a;
        const double b0 = u1 * a2 - u2 * a1, b1 = u2 * a0 - u0 * a2, b2 = u0 * a1 - u1 * a0;
        const double cp = cos(swivel[i]), sp = sin(swivel[i]);
        double *e = elbow_point + 3 * i;
        e[0] = u0 * along + rho * (cp * a0 + sp * b0);
        e[1] = u1 * along + rho * (cp * a1 + sp * b1);
        e[2] = u2 * along + rho * (cp * a2 + sp * b2);
        /* the elbow: theta4 about -x from the law of cosines, half angles without trigonometry */
        double c4 = (r2 - d1 * d1 - d2 * d2) * inv_2d1d2;
        c4 = c4 > 1 ? 1 : (c4 < -1 ? -1 : c4);
        double *qe = elbow + 4 * i;
        qe[0] = sqrt(0.5 * (1 + c4)); qe[1] = -sqrt(0.5 * (1 - c4)); qe[2] = 0.0; qe[3] = 0.0;
        /* the shoulder: q1 takes e3 to the upper arm z (shortest arc), q3 turns about the local z axis so that
         * the local y axis leans towards the forearm; Qs = q1 q3 */
        const double z0 = e[0] * inv_d1, z1 = e[1] * inv_d1, z2 = e[2] * inv_d1;
        double f0 = (w[0] - e[0]) * inv_d2, f1 = (w[1] - e[1]) * inv_d2, f2 = (w[2] - e[2]) * inv_d2;
        const double dot = f0 * z0 + f1 * z1 + f2 * z2;
        f0 -= dot * z0; f1 -= dot * z1; f2 -= dot * z2;  /* y, not normalised: only its direction matters */
        double pw, px, py;  /* q1 = (pw, px, py, 0), unnormalised */
        if (1.0 + z2 > 1e-12) { pw = 1.0 + z2; px = -z1; py = z0; }
        else { pw = 0.0; px = 1.0; py = 0.0; }  /* the upper arm hangs straight down: pi about x */
        const double inv_p = 1.0 / sqrt(pw * pw + px * px + py * py);
        pw *= inv_p; px *= inv_p; py *= inv_p;
        /* y in the frame of q1: conj(q1) f q1, only its x and y components are needed */
        const double tx = 2.0 * (py * f2), ty = 2.0 * (-px * f2), tz = 2.0 * (px * f1 - py * f0);
        const double lx = f0 - pw * tx + py * tz, ly = f1 - pw * ty - px * tz;
        /* q3 turns e2 to (lx, ly): cos = ly / |l|, sin = -lx / |l|; half angle from (|l| + ly, -lx) */
        const double l = sqrt(lx * lx + ly * ly);
        double hw = l + ly, hz = -lx;
        if (hw <= 1e-300 * l) { hw = 0.0; hz = 1.0; }  /* a half turn */
        const double inv_h = 1.0 / sqrt(hw * hw + hz * hz);
        hw *= inv_h; hz *= inv_h;
        double *qs = shoulder + 4 * i;
        double sw = pw * hw, sx = px * hw + py * hz, sy = py * hw - px * hz, sz = pw * hz;
        if (sw < 0) { sw = -sw; sx = -sx; sy = -sy; sz = -sz; }
        qs[0] = sw; qs[1] = sx; qs[2] = sy; qs[3] = sz;
    }
}
