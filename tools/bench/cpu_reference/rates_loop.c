/* A hand-written single-thread C loop doing wsph's fluid interaction, for the CPU comparison of
 * `python -m tools.bench.bench --c-reference` (how far Warp's CPU path is from plain C; README
 * "Performance").
 *
 * Same work per particle as one wsph force evaluation on the still block without walls:
 * particles sorted by cell (cells of (R + skin)/2, 5 row spans cut to the circle), pairs with
 * |r|^2 < R^2 (1 - 1e-4); per pair the Gaussian factor F = 2 w / h^2 exp(-r^2/h^2), the
 * pressure force -(p_i + p_j) V_j F r, the artificial viscosity, the velocity divergence, the
 * XSPH sum with W, and the hybrid delta-SPH diffusion (beta from the dynamic density jump,
 * psi = 2 (rho_j - rho_i) - beta (G_i + G_j).r); plus, once per 4 evaluations (RK4), the
 * renormalised density gradient pass (M, raw sums, 2x2 inverse). float32 throughout, as on the
 * device. Build and run:  gcc -O3 -march=native -ffast-math -o /tmp/rates_loop rates_loop.c -lm
 *                         /tmp/rates_loop 141 20      (141 x 141 particles, 20 evaluations)
 * It prints ns per particle per force evaluation (the renormalisation pass amortised over 4).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef struct { float x, z; } v2;

static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }

int main(int argc, char **argv) {
    int side = argc > 1 ? atoi(argv[1]) : 141, evals = argc > 2 ? atoi(argv[2]) : 20;
    int n = side * side;
    float dx = 1.0f / side, h = 4.0f / 3.0f * dx, R = 3 * h, rs = R + 0.25f * dx;
    float inv_h2 = 1 / (h * h), cut2 = R * R * (1 - 1e-4f), w_norm = 1 / (3.14159265f * h * h * (1 - 10 * expf(-9)));
    float w_shift = expf(-9), c0 = 31.32f, rho0 = 1000, g = 9.81f, alpha = 0.01f, eps = 0.25f, delta = 0.1f;
    float eta2 = 0.01f * h * h, drho_a = 0.003f * rho0, drho_m = 0.006f * rho0, kz = rho0 * g / (c0 * c0);
    float cell = rs / 2; int nx = (int)ceilf(1.0f / cell) + 1, nz = nx;
    v2 *x = malloc(n * sizeof(v2)), *u = malloc(n * sizeof(v2)), *G = malloc(n * sizeof(v2));
    v2 *du = malloc(n * sizeof(v2)), *dxdt = malloc(n * sizeof(v2));
    float *rho = malloc(n * 4), *m = malloc(n * 4), *drho = malloc(n * 4);
    int *first = calloc(nx * nz + 1, 4);
    srand(1);
    /* lattice in cell order: fill by cell (a counting sort), as wsph keeps it */
    int *key = malloc(n * 4), *cnt = calloc(nx * nz + 1, 4), k = 0;
    v2 *tmp = malloc(n * sizeof(v2));
    for (int i = 0; i < side; i++) for (int j = 0; j < side; j++, k++) {
        tmp[k].x = (i + 0.5f) * dx; tmp[k].z = (j + 0.5f) * dx;
        key[k] = (int)(tmp[k].z / cell) * nx + (int)(tmp[k].x / cell); cnt[key[k] + 1]++;
    }
    for (int c = 0; c < nx * nz; c++) cnt[c + 1] += cnt[c];
    for (int c = 0; c <= nx * nz; c++) first[c] = cnt[c];
    for (int i = 0; i < n; i++) x[cnt[key[i]]++] = tmp[i];
    for (int i = 0; i < n; i++) {
        float d = 1.0f - x[i].z;
        rho[i] = rho0 * expf(g * d / (c0 * c0)); m[i] = rho[i] * dx * dx;
        u[i].x = 1e-3f * (rand() / (float)RAND_MAX - 0.5f); u[i].z = 0;
    }
    volatile float sink = 0;
    double t_grad = 0, t_rates = 0;
    for (int e = 0; e < evals; e++) {
        double t0 = now();
        if (e % 4 == 0) { /* renormalised density gradient (paper eq. 5), once per RK4 step */
            for (int i = 0; i < n; i++) {
                float m00 = 0, m01 = 0, m10 = 0, m11 = 0, gx = 0, gz = 0;
                int iz = (int)(x[i].z / cell);
                for (int r = -2; r <= 2; r++) {
                    int z = iz + r; if (z < 0 || z >= nz) continue;
                    float gap = r > 0 ? z * cell - x[i].z : (r < 0 ? x[i].z - (z + 1) * cell : 0);
                    if (gap < 0) gap = 0; if (gap >= rs) continue;
                    float half = sqrtf(rs * rs - gap * gap);
                    int a = (int)floorf((x[i].x - half) / cell), b = (int)floorf((x[i].x + half) / cell);
                    if (a < 0) a = 0; if (b > nx - 1) b = nx - 1;
                    for (int j = first[z * nx + a]; j < first[z * nx + b + 1]; j++) {
                        float rx = x[j].x - x[i].x, rz = x[j].z - x[i].z, r2 = rx * rx + rz * rz;
                        if (j == i || r2 >= cut2) continue;
                        float f = 2 * w_norm * inv_h2 * expf(-r2 * inv_h2), v = m[j] / rho[j];
                        float wx = f * rx * v, wz = f * rz * v;
                        m00 += wx * rx; m01 += wx * rz; m10 += wz * rx; m11 += wz * rz;
                        gx += (rho[j] - rho[i]) * wx; gz += (rho[j] - rho[i]) * wz;
                    }
                }
                float det = m00 * m11 - m01 * m10;
                if (det > 0.05f) { G[i].x = (m11 * gx - m01 * gz) / det; G[i].z = (-m10 * gx + m00 * gz) / det; }
                else { G[i].x = gx; G[i].z = gz; }
            }
        }
        double t1 = now();
        for (int i = 0; i < n; i++) { /* the rates (paper eq. 1-9) */
            float pi_ = c0 * c0 * (rho[i] - rho0), fx = 0, fz = 0, vx = 0, vz = 0, div = 0, dif = 0, sx = 0, sz = 0;
            int iz = (int)(x[i].z / cell);
            for (int r = -2; r <= 2; r++) {
                int z = iz + r; if (z < 0 || z >= nz) continue;
                float gap = r > 0 ? z * cell - x[i].z : (r < 0 ? x[i].z - (z + 1) * cell : 0);
                if (gap < 0) gap = 0; if (gap >= rs) continue;
                float half = sqrtf(rs * rs - gap * gap);
                int a = (int)floorf((x[i].x - half) / cell), b = (int)floorf((x[i].x + half) / cell);
                if (a < 0) a = 0; if (b > nx - 1) b = nx - 1;
                for (int j = first[z * nx + a]; j < first[z * nx + b + 1]; j++) {
                    float rx = x[j].x - x[i].x, rz = x[j].z - x[i].z, r2 = rx * rx + rz * rz;
                    if (j == i || r2 >= cut2) continue;
                    float ex = expf(-r2 * inv_h2), f = 2 * w_norm * inv_h2 * ex, v = m[j] / rho[j];
                    float gwx = f * rx, gwz = f * rz, uxj = u[j].x - u[i].x, uzj = u[j].z - u[i].z;
                    float pj = c0 * c0 * (rho[j] - rho0);
                    fx -= (pi_ + pj) * v * gwx; fz -= (pi_ + pj) * v * gwz;
                    float pij = (uxj * rx + uzj * rz) / (r2 + eta2), cv = alpha * h * c0 * rho0 * pij * v;
                    vx += cv * gwx; vz += cv * gwz;
                    div += (uxj * gwx + uzj * gwz) * v;
                    float w = w_norm * (ex - w_shift);
                    sx += uxj * w * v; sz += uzj * w * v;
                    float jump = fabsf(rho[i] - rho[j] + kz * (x[i].z - x[j].z));
                    float beta = jump <= drho_a ? 1 : (jump >= drho_m ? 0 : (drho_m - jump) / (drho_m - drho_a));
                    float psi = 2 * (rho[j] - rho[i]) - beta * ((G[i].x + G[j].x) * rx + (G[i].z + G[j].z) * rz);
                    dif += psi * f * v;
                }
            }
            drho[i] = -rho[i] * div + delta * h * c0 * dif;
            du[i].x = (fx + vx) / rho[i]; du[i].z = (fz + vz) / rho[i] - g;
            dxdt[i].x = u[i].x + eps * sx; dxdt[i].z = u[i].z + eps * sz;
        }
        double t2 = now();
        t_grad += t1 - t0; t_rates += t2 - t1;
        for (int i = 0; i < n; i++) sink += drho[i] + du[i].x + dxdt[i].z;
    }
    printf("%d particles, %d evaluations: rates %.1f ns/particle/eval, gradient pass %.1f ns/particle "
           "(per RK4 step), total %.1f ns/particle/eval\n", n, evals, 1e9 * t_rates / ((double)n * evals),
           1e9 * t_grad / ((double)n * ((evals + 3) / 4)), 1e9 * (t_rates + t_grad) / ((double)n * evals));
    return 0;
}
