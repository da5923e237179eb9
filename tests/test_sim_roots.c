/* test_sim_roots.c — the polynomial root finder and the contact policy, on polynomials whose roots
 * are known by construction (products of linear factors), including the degenerate cases pool
 * produces: double roots, vanishing leading coefficients, roots at 0, clustered roots. */
#include <criterion/criterion.h>
#include <math.h>

#include "sim.h"
#include "test_sim_util.h"

/* c = k·(x − r0)(x − r1)(x − r2)(x − r3), ascending */
static void from_roots(const double *r, int n, double k, double *c)
{
    double p[5] = {k, 0, 0, 0, 0};
    int deg = 0;
    for (int i = 0; i < n; i++) {
        double q[5] = {0};
        for (int j = 0; j <= deg; j++) {
            q[j + 1] += p[j];
            q[j] -= r[i] * p[j];
        }
        deg++;
        for (int j = 0; j <= deg; j++) p[j] = q[j];
    }
    for (int j = 0; j <= 4; j++) c[j] = j <= deg ? p[j] : 0.0;
}

Test(sim_roots, four_separated_roots)
{
    double r[4] = {0.1, 0.2, 0.3, 0.4}, c[5], x[4];
    from_roots(r, 4, 3.0, c);
    cr_assert_eq(sim_poly_roots(c, 4, 0.0, 1.0, x), 4);
    for (int i = 0; i < 4; i++) cr_assert_float_eq(x[i], r[i], 1e-14, "root %d: %.17g", i, x[i]);
    cr_assert_eq(sim_poly_roots(c, 4, 0.15, 0.35, x), 2);
    cr_assert_float_eq(x[0], 0.2, 1e-14);
}

Test(sim_roots, random_quartics_with_known_roots)
{
    uint64_t s = 12345;
    for (int k = 0; k < 20000; k++) {
        double r[4], c[5], x[4];
        for (int i = 0; i < 4; i++) r[i] = tu_rand(&s) * 2.0 - 0.5;
        for (int i = 1; i < 4; i++) /* sort */
            for (int j = i; j > 0 && r[j] < r[j - 1]; j--) {
                double tmp = r[j];
                r[j] = r[j - 1];
                r[j - 1] = tmp;
            }
        double minsep = 1;
        for (int i = 1; i < 4; i++) minsep = fmin(minsep, r[i] - r[i - 1]);
        if (minsep < 1e-3) continue;
        from_roots(r, 4, tu_rand(&s) < 0.5 ? -1e-3 : 7.0, c);
        int n = sim_poly_roots(c, 4, -1.0, 2.0, x);
        cr_assert_eq(n, 4, "case %d", k);
        for (int i = 0; i < 4; i++) cr_assert_float_eq(x[i], r[i], 1e-9, "case %d root %d", k, i);
    }
}

Test(sim_roots, vanishing_leading_coefficients_fall_back_to_lower_degree)
{
    double x[4];
    double quad[5] = {0.02, -0.3, 1.0, 0.0, 0.0}; /* (x − 0.1)(x − 0.2) */
    cr_assert_eq(sim_poly_roots(quad, 4, 0.0, 1.0, x), 2);
    cr_assert_float_eq(x[0], 0.1, 1e-15);
    cr_assert_float_eq(x[1], 0.2, 1e-15);
    double tiny[5] = {0.02, -0.3, 1.0, 1e-25, 1e-30}; /* the same, with noise in the leading terms */
    cr_assert_eq(sim_poly_roots(tiny, 4, 0.0, 1.0, x), 2);
    cr_assert_float_eq(x[0], 0.1, 1e-14);
    cr_assert_float_eq(x[1], 0.2, 1e-14);
    double lin[5] = {-0.5, 2.0, 0, 0, 0};
    cr_assert_eq(sim_poly_roots(lin, 4, 0.0, 1.0, x), 1);
    cr_assert_float_eq(x[0], 0.25, 0);
    double cst[5] = {1.0, 0, 0, 0, 0};
    cr_assert_eq(sim_poly_roots(cst, 4, 0.0, 1.0, x), 0);
    double zero[5] = {0};
    cr_assert_eq(sim_poly_roots(zero, 4, 0.0, 1.0, x), 0);
}

Test(sim_roots, clustered_and_double_roots)
{
    double r[4] = {0.3, 0.3 + 1e-6, 0.7, 0.9}, c[5], x[4];
    from_roots(r, 4, 1.0, c);
    cr_assert_eq(sim_poly_roots(c, 4, 0.0, 1.0, x), 4);
    /* a 1e-6 cluster is conditioned to about eps / |p'(root)| ≈ 1e-16 / 2.4e-7 ≈ 5e-10 */
    cr_assert_float_eq(x[0], 0.3, 2e-9);
    cr_assert_float_eq(x[1], 0.3 + 1e-6, 2e-9);
    /* a true double root: found once, or (by rounding) as a pair within sqrt(eps) of it */
    double d[4] = {0.5, 0.5, -1.0, 2.0};
    from_roots(d, 4, 1.0, c);
    int n = sim_poly_roots(c, 4, 0.0, 1.0, x);
    cr_assert(n >= 1 && n <= 2);
    for (int i = 0; i < n; i++) cr_assert_float_eq(x[i], 0.5, 1e-7);
}

Test(sim_roots, contact_policy)
{
    double c[5];
    /* separated, then contact at 0.25 (f decreasing through 0) */
    double r1[2] = {0.25, 0.75};
    from_roots(r1, 2, 1.0, c);
    cr_assert_float_eq(sim_first_contact(c, 4, 1.0, 1e-12, 0.0), 0.25, 1e-15);
    /* window ends before the contact */
    cr_assert(isinf(sim_first_contact(c, 4, 0.2, 1e-12, 0.0)));
    /* touching at 0 and approaching (f' < 0): contact now */
    double r2[2] = {0.0, 0.5};
    from_roots(r2, 2, 1.0, c); /* f = x² − 0.5x: f(0) = 0, f'(0) < 0 */
    cr_assert_eq(sim_first_contact(c, 4, 1.0, 1e-12, 0.0), 0.0);
    /* touching at 0 and separating, never coming back: no contact (no invented collision) */
    double r2b[2] = {0.0, -0.5};
    from_roots(r2b, 2, 1.0, c); /* f = x² + 0.5x */
    cr_assert(isinf(sim_first_contact(c, 4, 1.0, 1e-12, 0.0)));
    /* touching and separating, then approaching again: the later contact */
    double r3[3] = {0.0, 0.4, 0.6};
    from_roots(r3, 3, 1.0, c); /* f(0) = 0, f > 0 on (0, 0.4), f < 0 on (0.4, 0.6) */
    cr_assert_float_eq(sim_first_contact(c, 4, 1.0, 1e-12, 0.0), 0.4, 1e-14);
    /* slightly overlapping (rounding) and separating: no contact */
    double sep[5] = {-1e-20, 1.0, 0, 0, 0};
    cr_assert(isinf(sim_first_contact(sep, 4, 1.0, 1e-12, 0.0)));
    /* a graze that never reaches contact, and one that just does */
    double graze[5] = {0.25 + 1e-12, -1.0, 1.0, 0, 0}; /* (x − 0.5)² + 1e-12 */
    cr_assert(isinf(sim_first_contact(graze, 4, 1.0, 1e-15, 0.0)));
    double touch[5] = {0.25 - 1e-12, -1.0, 1.0, 0, 0};
    cr_assert_float_eq(sim_first_contact(touch, 4, 1.0, 1e-15, 0.0), 0.5 - 1e-6, 1e-10);
    /* touching and at relative rest, then pushed together: event once f has fallen by tol */
    double push[5] = {0.0, 0.0, -1.0, 0, 0};
    cr_assert_float_eq(sim_first_contact(push, 4, 1.0, 1e-12, 0.0), 1e-6, 1e-12);
    /* touching and approaching, but slower than tol_rate: deferred the same way */
    double slow[5] = {0.0, -1e-10, 0.0, 0, 0};
    cr_assert_float_eq(sim_first_contact(slow, 4, 1e3, 1e-12, 1e-9), 1e-2, 1e-12);
    cr_assert_eq(sim_first_contact(slow, 4, 1e3, 1e-12, 1e-11), 0.0);
    /* a gap within the touching tolerance closing slowly: contact when it has closed, not later */
    double gap[5] = {1e-13, -1e-10, 0.0, 0, 0};
    cr_assert_float_eq(sim_first_contact(gap, 4, 1e3, 1e-12, 1e-9), 1e-3, 1e-15);
}

Test(sim_roots, rolling_side_by_side_is_no_collision)
{
    /* Two balls rolling parallel, exactly touching side by side at the same speed: the distance is
     * constant (a degenerate quartic: every coefficient but the constant vanishes). */
    sim_ball_def b[2] = {tu_ball(0, 0.0, 0.0), tu_ball(1, 0.0, 2 * T_R)};
    b[0].v = b[1].v = v3(1.0, 0, 0);
    b[0].w = b[1].w = v3(0, 1.0 / T_R, 0);
    sim_world *w = tu_cloth_world(b, 2, NULL);
    cr_assert_not_null(w);
    sim_run(w, 30.0);
    sim_stats st = sim_get_stats(w);
    cr_assert_eq(st.collisions, 0);
    cr_assert(sim_at_rest(w));
    sim_destroy(w);
}

/* Quartics of true degree 4 with four known roots (the path on which sim_first_contact finds the
 * breakpoints one at a time): the contact is the first root in (0, hi] at which f falls through
 * zero, known from the roots and the sign of the leading coefficient (k > 0: f falls through r0
 * and r2; k < 0: through r1 and r3), or none. */
Test(sim_roots, first_contact_of_quartics_with_known_roots)
{
    uint64_t s = 777;
    int found = 0, none = 0, later = 0; /* later: a contact with roots on both sides of 0 */
    for (int n = 0; n < 20000; n++) {
        double r[4], c[5];
        for (int i = 0; i < 4; i++) r[i] = tu_rand(&s) * 2.0 - 0.5;
        for (int i = 1; i < 4; i++)
            for (int j = i; j > 0 && r[j] < r[j - 1]; j--) {
                double tmp = r[j];
                r[j] = r[j - 1];
                r[j - 1] = tmp;
            }
        double minsep = 1;
        for (int i = 1; i < 4; i++) minsep = fmin(minsep, r[i] - r[i - 1]);
        if (minsep < 1e-3 || fabs(r[0]) < 1e-3 || fabs(r[1]) < 1e-3 || fabs(r[2]) < 1e-3 || fabs(r[3]) < 1e-3)
            continue;
        double k = tu_rand(&s) < 0.5 ? -2.0 : 5.0, hi = 1.5 * tu_rand(&s);
        from_roots(r, 4, k, c);
        if (!(c[0] > 1e-6)) continue; /* apart at 0 */
        double want = INFINITY;
        for (int i = k > 0 ? 0 : 1; i < 4; i += 2)
            if (r[i] > 0.0 && r[i] <= hi) {
                want = r[i];
                break;
            }
        double got = sim_first_contact(c, 4, hi, 1e-15, 0.0);
        if (isinf(want)) {
            cr_assert(isinf(got), "case %d: no contact expected, got %.17g", n, got);
            none++;
        } else {
            cr_assert_float_eq(got, want, 1e-9, "case %d: %.17g, want %.17g", n, got, want);
            found++;
            later += r[0] < 0.0; /* a maximum of f between the roots on either side of 0: often in (0, want) */
        }
    }
    cr_assert_gt(found, 1000);
    cr_assert_gt(none, 1000);
    cr_assert_gt(later, 500);
}
