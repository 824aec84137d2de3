/* One RK4 piece of the rigid body behind its velocity loop, for a batch of draws.
 *
 * The same operations, in the same order, as quadsyn/sim/batch_plant.py (BatchVelocityLoop.f
 * and the loop's RK4 step), on one draw at a time: compiled without contraction of a*b + c
 * into a fused multiply-add (-ffp-contract=off) and without -ffast-math, so every operation
 * rounds as numpy's does. Layout: x is (nx, B) row-major (x[i * B + b]); u, w and h hold the
 * n selected draws (u[i * n + c]); cols maps selected draw c to column b (NULL: c = b).
 */
#include <math.h>
#include <stddef.h>

#define NX 15

typedef struct {
    double kv[3], ki[3], g, xi_max, tilt_max, k_r, c_att, c_rate, u_min, u_max;
    double T_inv[16], T[16];
} Constants;

static double wrap(double a) {               /* (a + pi) % (2 pi) - pi, numpy's remainder */
    const double b = 2.0 * M_PI;
    double r = fmod(a + M_PI, b);
    if (r != 0.0) {
        if (r < 0.0) r += b;
    } else {
        r = 0.0;
    }
    return r - M_PI;
}

static double sgn(double v) {                /* np.sign */
    if (v > 0.0) return 1.0;
    if (v < 0.0) return -1.0;
    return v;                                /* 0 and nan as they are */
}

static void rhs(const double *x, const double *u, const double *w, double mass,
                double Jx, double Jy, double Jz, const double *drag, const Constants *k,
                double *dx) {
    const double wa = x[0], wb = x[1], wg = x[2], a = x[3], b = x[4], g = x[5];
    const double sa = sin(a), ca = cos(a), sb = sin(b), cb = cos(b), sg = sin(g), cg = cos(g);
    const double v0 = x[6], v1 = x[7], v2 = x[8];
    const double vh0 = cg * v0 + sg * v1, vh1 = -sg * v0 + cg * v1;
    const double e[3] = {u[0] - vh0, u[1] - vh1, u[2] - v2};
    const double f0 = k->kv[0] * e[0] + k->ki[0] * x[12];
    const double f1 = k->kv[1] * e[1] + k->ki[1] * x[13];
    const double f2 = k->kv[2] * e[2] + k->ki[2] * x[14] + k->g;
    const double norm = sqrt(f0 * f0 + f1 * f1 + f2 * f2);
    double q = -f1 / norm;
    q = (q < -1.0) ? -1.0 : q;               /* np.maximum / np.minimum: nan stays nan */
    q = (q > 1.0) ? 1.0 : q;
    double a_d = asin(q), b_d = atan2(f0, f2);
    const double yaw_acc = k->k_r * (u[3] - (sa * wb + ca * wg) / cb);
    const double tilt = hypot(a_d, b_d);
    if (tilt > k->tilt_max) {
        a_d = a_d * k->tilt_max / tilt;
        b_d = b_d * k->tilt_max / tilt;
    }
    double M[4], mot[4], v[4];
    M[0] = mass * norm;
    M[1] = Jx * (k->c_att * wrap(a_d - a) - k->c_rate * wa);
    M[2] = Jy * (k->c_att * wrap(b_d - b) - k->c_rate * wb);
    M[3] = Jz * yaw_acc;
    for (int i = 0; i < 4; i++) {
        double s = k->T_inv[4 * i] * M[0] + k->T_inv[4 * i + 1] * M[1]
                   + k->T_inv[4 * i + 2] * M[2] + k->T_inv[4 * i + 3] * M[3];
        s = (s < k->u_min) ? k->u_min : s;
        mot[i] = (s > k->u_max) ? k->u_max : s;
    }
    for (int i = 0; i < 4; i++)
        v[i] = k->T[4 * i] * mot[0] + k->T[4 * i + 1] * mot[1] + k->T[4 * i + 2] * mot[2]
               + k->T[4 * i + 3] * mot[3];
    dx[0] = (v[1] - (Jz - Jy) * wb * wg) / Jx;
    dx[1] = (v[2] - (Jx - Jz) * wa * wg) / Jy;
    dx[2] = (v[3] - (Jy - Jx) * wa * wb) / Jz;
    dx[3] = wa + sa * sb / cb * wb + ca * sb / cb * wg;
    dx[4] = ca * wb - sa * wg;
    dx[5] = (sa * wb + ca * wg) / cb;
    const double acc = v[0] / mass;
    const double r0 = w ? v0 - w[0] : v0, r1 = w ? v1 - w[1] : v1, r2 = w ? v2 - w[2] : v2;
    const double d0 = -drag[0] * (cg * r0 + sg * r1) / mass;
    const double d1 = -drag[1] * (-sg * r0 + cg * r1) / mass;
    const double d2 = -drag[2] * r2 / mass;
    dx[6] = acc * (cg * sb * ca + sg * sa) + (cg * d0 - sg * d1);
    dx[7] = acc * (sg * sb * ca - cg * sa) + (sg * d0 + cg * d1);
    dx[8] = acc * cb * ca - k->g + d2;
    dx[9] = v0;
    dx[10] = v1;
    dx[11] = v2;
    for (int i = 0; i < 3; i++) {
        const double xi = x[12 + i];
        dx[12 + i] = (fabs(xi) >= k->xi_max && sgn(e[i]) == sgn(xi)) ? 0.0 : e[i];
    }
}

void quadsyn_vl_rk4(int n, int B, double *x, const long *cols, const double *u,
                    const double *w, const double *h, const double *mass, const double *J,
                    const double *drag, const Constants *k) {
    for (int c = 0; c < n; c++) {
        const long b = cols ? cols[c] : c;
        double x0[NX], xt[NX], k1[NX], k2[NX], k3[NX], k4[NX], uc[4], wc[3], dc[3];
        for (int i = 0; i < NX; i++) x0[i] = x[i * (long)B + b];
        for (int i = 0; i < 4; i++) uc[i] = u[i * (long)n + c];
        if (w)
            for (int i = 0; i < 3; i++) wc[i] = w[i * (long)n + c];
        for (int i = 0; i < 3; i++) dc[i] = drag[i * (long)B + b];
        const double Jx = J[b], Jy = J[B + b], Jz = J[2 * (long)B + b], m = mass[b];
        const double hs = h[c], hh = 0.5 * hs, h6 = hs / 6.0;
        const double *wp = w ? wc : NULL;
        rhs(x0, uc, wp, m, Jx, Jy, Jz, dc, k, k1);
        for (int i = 0; i < NX; i++) xt[i] = x0[i] + hh * k1[i];
        rhs(xt, uc, wp, m, Jx, Jy, Jz, dc, k, k2);
        for (int i = 0; i < NX; i++) xt[i] = x0[i] + hh * k2[i];
        rhs(xt, uc, wp, m, Jx, Jy, Jz, dc, k, k3);
        for (int i = 0; i < NX; i++) xt[i] = x0[i] + hs * k3[i];
        rhs(xt, uc, wp, m, Jx, Jy, Jz, dc, k, k4);
        for (int i = 0; i < NX; i++)
            x[i * (long)B + b] = x0[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}
