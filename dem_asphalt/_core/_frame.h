/* How the stored tangential vectors of a contact turn over one step (docs/physics.md §5.3, D18),
 * for the binder kernel (_binder_film_law.pxi). In C so that the compiler always inlines it: it
 * runs for every stored vector of every contact (as Cython functions the rotations were called,
 * not inlined, and re-read their frame from memory for every vector). */
#ifndef DEM_FRAME_H
#define DEM_FRAME_H

typedef struct {
    int turn;                     /* the normal moved (n_prev exists): M applies */
    double m[9];                  /* M = S A row major: A the minimal rotation, S the twist */
} dem_frame;

/* M = S A with A v = c v + w x v + (w.v) w inv (c = n_prev . n, w = n_prev x n, inv = 1/(1 + c))
 * and, if twist, S v = ct v + st n x v + (1 - ct)(n.v) n (Rodrigues; else S = I). */
static inline __attribute__((always_inline)) void
dem_frame_set(dem_frame *R, double c, double w0, double w1, double w2, double inv,
              const double *n, int twist, double ct, double st)
{
    double a0 = c + w0 * w0 * inv, a1 = -w2 + w0 * w1 * inv, a2 = w1 + w0 * w2 * inv;
    double a3 = w2 + w1 * w0 * inv, a4 = c + w1 * w1 * inv, a5 = -w0 + w1 * w2 * inv;
    double a6 = -w1 + w2 * w0 * inv, a7 = w0 + w2 * w1 * inv, a8 = c + w2 * w2 * inv;
    double *m = R->m;
    R->turn = 1;
    if (!twist) {
        m[0] = a0; m[1] = a1; m[2] = a2; m[3] = a3; m[4] = a4;
        m[5] = a5; m[6] = a6; m[7] = a7; m[8] = a8;
        return;
    }
    double k = 1.0 - ct, n0 = n[0], n1 = n[1], n2 = n[2];
    double b0 = ct + k * n0 * n0, b1 = -st * n2 + k * n0 * n1, b2 = st * n1 + k * n0 * n2;
    double b3 = st * n2 + k * n1 * n0, b4 = ct + k * n1 * n1, b5 = -st * n0 + k * n1 * n2;
    double b6 = -st * n1 + k * n2 * n0, b7 = st * n0 + k * n2 * n1, b8 = ct + k * n2 * n2;
    m[0] = b0 * a0 + b1 * a3 + b2 * a6; m[1] = b0 * a1 + b1 * a4 + b2 * a7;
    m[2] = b0 * a2 + b1 * a5 + b2 * a8; m[3] = b3 * a0 + b4 * a3 + b5 * a6;
    m[4] = b3 * a1 + b4 * a4 + b5 * a7; m[5] = b3 * a2 + b4 * a5 + b5 * a8;
    m[6] = b6 * a0 + b7 * a3 + b8 * a6; m[7] = b6 * a1 + b7 * a4 + b8 * a7;
    m[8] = b6 * a2 + b7 * a5 + b8 * a8;
}

/* v = M vec (vec if the normal did not move); vec and v may be the same array. */
static inline __attribute__((always_inline)) void
dem_turned(const dem_frame *R, const double *vec, double *v)
{
    double x = vec[0], y = vec[1], z = vec[2];
    if (R->turn) {
        const double *m = R->m;
        v[0] = m[0] * x + m[1] * y + m[2] * z;
        v[1] = m[3] * x + m[4] * y + m[5] * z;
        v[2] = m[6] * x + m[7] * y + m[8] * z;
    } else {
        v[0] = x; v[1] = y; v[2] = z;
    }
}

#endif
