/* roots.c — real roots of polynomials of degree <= 4 on an interval, and the contact policy.
 *
 * Why not Ferrari / Algorithm 1010? A closed-form quartic (even the careful one of Orellana & De
 * Michele, ACM TOMS 46(2), 2020, Algorithm 1010) returns all complex roots, and its accuracy in the
 * near-degenerate cases that pool produces (two balls rolling side by side: a double root; a shot
 * parallel to a rail: vanishing leading coefficients; touching balls: a root at 0) depends on
 * delicate case analysis. The event finder only needs the *real roots inside a known interval
 * [lo, hi]*, and for that interval isolation by the derivative chain is exact in logic and cannot
 * miss a sign change:
 *   - the real roots of p' split [lo, hi] into pieces on which p is monotone (recursively: the
 *     roots of p' come from p'', down to a quadratic solved in closed form, Numerical Recipes §5.6
 *     stable form q = -(b + sgn(b)·sqrt(b² - 4ac))/2, x = q/a, c/q);
 *   - a monotone piece holds a root iff p changes sign over it, and that root is found by a
 *     safeguarded Newton iteration that keeps a sign-changing bracket (Newton steps that leave the
 *     bracket or stall are replaced by bisection), run until the bracket cannot shrink in double
 *     precision. The bracket *is* the residual check: the result is a point where p changes sign.
 * Nothing divides by a leading coefficient except the closed-form quadratic, where a tiny leading
 * coefficient only throws the far root out of the interval; an exactly zero one drops the degree
 * (linear and constant cases handled explicitly). Cost: a handful of Horner evaluations per piece.
 *
 * Determinism: only +, -, *, / and sqrt, evaluated in a fixed order (-ffp-contract=off).
 */
#include <math.h>

#include "internal.h"

/* c[deg] x^deg + ... + c[0] by Horner's rule; the degrees of this file written out (no loop
 * control, the same operations in the same order as the loop) */
static inline double horner(const double *c, int deg, double x)
{
    switch (deg) {
    case 2: return (c[2] * x + c[1]) * x + c[0];
    case 3: return ((c[3] * x + c[2]) * x + c[1]) * x + c[0];
    case 4: return (((c[4] * x + c[3]) * x + c[2]) * x + c[1]) * x + c[0];
    default: {
        double r = c[deg];
        for (int k = deg - 1; k >= 0; k--) r = r * x + c[k];
        return r;
    }
    }
}

/* Root of the monotone p on [a, b] with p(a), p(b) of opposite signs (or one zero): Newton's
 * method kept inside a shrinking sign-changing bracket (a step that would leave it is replaced
 * by bisection), from the regula falsi point, until the step is below 2 ulp. The result is then
 * moved, ulp by ulp, to the side of a (p has a's sign or is 0 there), so that a contact time
 * never lies past the contact.
 * Written once (bracket_solve_deg) and instantiated for the degrees 2, 3 and 4 with the degree a
 * constant, so that the compiler unrolls the Horner loops (half of this solver's instructions
 * were the loops' control): the same operations in the same order, so the same bits. The
 * derivative's coefficients k·c[k] are formed once per solve instead of once per evaluation
 * (the same products). */
static inline __attribute__((always_inline)) double bracket_solve_deg(const double *c, const int deg, double a,
                                                                      double b, double fa)
{
    const double a0 = a;
    double dc[5];
    for (int k = 1; k <= deg; k++) dc[k] = (double)k * c[k];
    double fb = horner(c, deg, b);
    int pos = fa > 0.0;
    double x = fb != fa ? a - fa * (b - a) / (fb - fa) : 0.5 * (a + b);
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    for (int it = 0; it < 100; it++) {
        double fx = horner(c, deg, x);
        if (fx == 0.0) return x;
        if ((fx > 0.0) == pos) a = x;
        else b = x;
        double d = 0.0; /* horner_d(c, deg, x), from dc */
        for (int k = deg; k >= 1; k--) d = d * x + dc[k];
        double xn = d != 0.0 ? x - fx / d : 0.5 * (a + b);
        if (!(xn > a && xn < b)) xn = 0.5 * (a + b);
        double step = fabs(xn - x);
        x = xn;
        if (step <= 4e-16 * fabs(x) + 1e-300 || !(0.5 * (a + b) > a && 0.5 * (a + b) < b)) break;
    }
    /* to the side of a */
    for (int k = 0; k < 64; k++) {
        double fx = horner(c, deg, x);
        if (fx == 0.0 || (fx > 0.0) == pos || x <= a0) break;
        x = nextafter(x, a0);
    }
    return x < a0 ? a0 : x;
}

static double bracket_solve(const double *c, int deg, double a, double b, double fa)
{
    switch (deg) {
    case 2: return bracket_solve_deg(c, 2, a, b, fa);
    case 3: return bracket_solve_deg(c, 3, a, b, fa);
    case 4: return bracket_solve_deg(c, 4, a, b, fa);
    default: return bracket_solve_deg(c, deg, a, b, fa);
    }
}

/* Real roots of the quadratic c0 + c1 x + c2 x² in [lo, hi], ascending. */
static int quad_roots(double c0, double c1, double c2, double lo, double hi, double *r)
{
    int n = 0;
    double x[2];
    if (c2 == 0.0) {
        if (c1 == 0.0) return 0;
        x[n++] = -c0 / c1;
    } else {
        double disc = c1 * c1 - 4.0 * c2 * c0;
        if (disc < 0.0) return 0;
        double sq = sqrt(disc);
        double q = -0.5 * (c1 + (c1 >= 0.0 ? sq : -sq));
        if (q == 0.0) {
            x[n++] = 0.0; /* c0 = c1 = 0: a double root at 0 */
        } else {
            double x1 = q / c2, x2 = c0 / q;
            if (x1 > x2) {
                double t = x1;
                x1 = x2;
                x2 = t;
            }
            x[n++] = x1;
            if (x2 != x1) x[n++] = x2;
        }
    }
    int m = 0;
    for (int i = 0; i < n; i++)
        if (x[i] >= lo && x[i] <= hi) r[m++] = x[i];
    return m;
}

/* Breakpoints: lo, the real roots of p' strictly inside (lo, hi), hi. Returns their count. */
static int monotone_pieces(const double *c, int deg, double lo, double hi, double *bp)
{
    double d[4];
    for (int k = 1; k <= deg; k++) d[k - 1] = (double)k * c[k];
    double cr[4];
    int nc = sim_poly_roots(d, deg - 1, lo, hi, cr);
    int n = 0;
    bp[n++] = lo;
    for (int i = 0; i < nc; i++)
        if (cr[i] > bp[n - 1] && cr[i] < hi) bp[n++] = cr[i];
    bp[n++] = hi;
    return n;
}

int sim_poly_roots(const double *c, int deg, double lo, double hi, double *roots)
{
    while (deg > 0 && c[deg] == 0.0) deg--;
    if (deg <= 0 || !(lo <= hi)) return 0;
    if (deg <= 2) return quad_roots(c[0], c[1], deg == 2 ? c[2] : 0.0, lo, hi, roots);
    double bp[6];
    int nb = monotone_pieces(c, deg, lo, hi, bp);
    int n = 0;
    double fa = horner(c, deg, bp[0]);
    for (int i = 0; i + 1 < nb; i++) {
        double a = bp[i], b = bp[i + 1];
        double fb = horner(c, deg, b);
        double x;
        int found = 0;
        if (fa == 0.0) {
            x = a;
            found = 1;
        } else if (fb == 0.0) {
            x = b;
            found = i + 2 == nb; /* an interior breakpoint root is reported by the next piece */
        } else if ((fa > 0.0) != (fb > 0.0)) {
            x = bracket_solve(c, deg, a, b, fa);
            found = 1;
        }
        if (found && (n == 0 || x > roots[n - 1])) roots[n++] = x;
        fa = fb;
    }
    return n;
}

/* The real roots of the cubic d on [lo, hi] one at a time, ascending: sim_poly_roots(d, 3, lo,
 * hi, ...) taken apart (the same pieces of d' found at once, then each piece's root solved only
 * when asked for), so that the caller stops solving once it has what it needs: the same roots,
 * the same bits. d[3] != 0. */
typedef struct {
    const double *d;
    double bp[6], fa, last;
    int nb, i, n;
} cubic_roots;

static void cubic_roots_start(cubic_roots *g, const double *d, double lo, double hi)
{
    g->d = d;
    g->nb = monotone_pieces(d, 3, lo, hi, g->bp);
    g->fa = horner(d, 3, g->bp[0]);
    g->i = 0;
    g->n = 0;
    g->last = 0.0;
}

static int cubic_roots_next(cubic_roots *g, double *out)
{
    while (g->i + 1 < g->nb) {
        double a = g->bp[g->i], b = g->bp[g->i + 1];
        double fb = horner(g->d, 3, b);
        double x = 0.0;
        int found = 0;
        if (g->fa == 0.0) {
            x = a;
            found = 1;
        } else if (fb == 0.0) {
            x = b;
            found = g->i + 2 == g->nb; /* an interior breakpoint root is reported by the next piece */
        } else if ((g->fa > 0.0) != (fb > 0.0)) {
            x = bracket_solve_deg(g->d, 3, a, b, g->fa);
            found = 1;
        }
        g->fa = fb;
        g->i++;
        if (found && (g->n == 0 || x > g->last)) {
            g->last = x;
            g->n++;
            *out = x;
            return 1;
        }
    }
    return 0;
}

/* One monotone piece [a, b] of f with fa = f(a), fb = f(b) (sim_first_contact's loop): 1 and
 * the contact time in *tau if it holds the contact, else 0 (the caller goes on to the next piece). */
static inline __attribute__((always_inline)) int contact_in_piece(const double *c, int deg, double a, double b,
                                                                  double fa, double fb, double tol, double *tau)
{
    if (fb < fa) { /* decreasing: the bodies approach */
        if (fa > 0.0) {
            if (fb <= 0.0) {
                *tau = bracket_solve(c, deg, a, b, fa);
                return 1;
            }
        } else {
            /* overlapping (by rounding) where they start to approach, with f' = 0 there: an
             * event at a would change nothing and come back; wait until f has fallen by tol */
            double target = fa - tol;
            if (fb <= target) {
                double s[5];
                for (int k = 0; k <= deg; k++) s[k] = c[k];
                s[0] -= target;
                *tau = bracket_solve(s, deg, a, b, fa - target);
                return 1;
            }
        }
    }
    return 0;
}

double sim_first_contact(const double *c, int deg, double hi, double tol, double tol_rate)
{
    while (deg > 0 && c[deg] == 0.0) deg--;
    if (deg == 0 || !(hi >= 0.0)) return SIM_INF;
    if (c[0] <= tol && c[1] < -tol_rate) return 0.0; /* touching and approaching now */
    if (deg == 4) {
        /* the pieces one at a time, each breakpoint (a root of f') solved only when the pieces
         * before it held no contact: the pieces, breakpoints and contact of the loop below */
        double d[4];
        for (int k = 1; k <= 4; k++) d[k - 1] = (double)k * c[k];
        cubic_roots g;
        cubic_roots_start(&g, d, 0.0, hi);
        double a = 0.0, fa = horner(c, 4, 0.0);
        for (;;) {
            double b = hi, r;
            int more = 0;
            while (cubic_roots_next(&g, &r))
                if (r > a && r < hi) {
                    b = r;
                    more = 1;
                    break;
                }
            double fb = horner(c, 4, b), tau;
            if (contact_in_piece(c, 4, a, b, fa, fb, tol, &tau)) return tau;
            if (!more) return SIM_INF;
            fa = fb;
            a = b;
        }
    }
    double bp[6];
    int nb = deg == 1 ? 2 : monotone_pieces(c, deg, 0.0, hi, bp);
    if (deg == 1) {
        bp[0] = 0.0;
        bp[1] = hi;
    }
    double fa = horner(c, deg, 0.0);
    for (int i = 0; i + 1 < nb; i++) {
        double a = bp[i], b = bp[i + 1];
        double fb = horner(c, deg, b), tau;
        if (contact_in_piece(c, deg, a, b, fa, fb, tol, &tau)) return tau;
        fa = fb;
    }
    return SIM_INF;
}
