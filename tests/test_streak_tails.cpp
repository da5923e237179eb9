/* test_streak_tails.cpp — the profile's 3-sigma interval over a column-variance scale estimated from
 * few columns (issue 19, item 2): t_sigma_factor, t_nu^-1(Phi(3)) / 3, against the closed forms of
 * Student's t quantile at nu = 1 (Cauchy: tan(pi (p - 1/2))), nu = 2 ((2p - 1) / sqrt(2 p (1 - p)))
 * and nu = 4 (4 p (1 - p) = a: t = 2 sqrt(q - 1), q = cos(acos(sqrt a) / 3) / sqrt a), and the
 * Cornish-Fisher expansion at large nu (Abramowitz & Stegun 26.7.5). */
#include <criterion/criterion.h>

#include <algorithm>
#include <cmath>

#include "streak_measure.h"

using streak_internal::t_sigma_factor;

namespace {
/* the normal's two-sided 3-sigma probability, as a quantile of t: p = Phi(3) */
double p3() { return 0.5 + 0.5 * std::erf(3.0 / std::sqrt(2.0)); }
} // namespace

TestSuite(streak_tails);

Test(streak_tails, t_sigma_factor_is_students_quantile)
{
    const double p = p3();
    const double t1 = std::tan(M_PI * (p - 0.5));
    const double t2 = (2.0 * p - 1.0) / std::sqrt(2.0 * p * (1.0 - p));
    const double a = 4.0 * p * (1.0 - p), q = std::cos(std::acos(std::sqrt(a)) / 3.0) / std::sqrt(a);
    const double t4 = 2.0 * std::sqrt(q - 1.0);
    cr_expect_float_eq(t_sigma_factor(1.0), t1 / 3.0, 1e-6 * t1, "nu 1: %.9g, Cauchy %.9g", t_sigma_factor(1.0), t1 / 3.0);
    cr_expect_float_eq(t_sigma_factor(2.0), t2 / 3.0, 1e-7 * t2, "nu 2: %.9g, closed form %.9g", t_sigma_factor(2.0), t2 / 3.0);
    cr_expect_float_eq(t_sigma_factor(4.0), t4 / 3.0, 1e-7 * t4, "nu 4: %.9g, closed form %.9g", t_sigma_factor(4.0), t4 / 3.0);
    /* large nu: z + (z^3 + z) / (4 nu) + (5 z^5 + 16 z^3 + 3 z) / (96 nu^2) + O(nu^-3), z = 3 */
    for (double nu : {200.0, 1000.0}) {
        const double cf = 3.0 + 30.0 / (4.0 * nu) + 1656.0 / (96.0 * nu * nu);
        cr_expect_float_eq(t_sigma_factor(nu), cf / 3.0, 2e-6, "nu %g: %.9g, Cornish-Fisher %.9g", nu, t_sigma_factor(nu),
                           cf / 3.0);
    }
    /* wider the fewer the degrees of freedom, 1 in the limit, none at nu <= 0 */
    double prev = HUGE_VAL;
    for (double nu = 1.0; nu <= 64.0; nu *= 2.0) {
        const double f = t_sigma_factor(nu);
        cr_expect(f > 1.0 && f < prev, "nu %g: %g (before %g)", nu, f, prev);
        prev = f;
    }
    cr_expect_eq(t_sigma_factor(1e7), 1.0);
    cr_expect(std::isinf(t_sigma_factor(0.0)));
}

/* square_root_rms, the stated sigma of a coverage profile streak shorter than the ball (its column
 * sums measure L^2; docs/streak.md): the RMS of sqrt(max(0, Lp^2 + e)) - Lp for e ~ N(0, ss^2),
 * against the expectation summed directly over e (the midpoint rule on [-12 ss, 12 ss] in 400,000
 * parts, the normal's density normalised on the same grid), and its two limits: ss / 2 Lp where
 * Lp^2 >> ss (the linearisation at Lp), sqrt(ss / sqrt(2 pi)) at Lp = 0 (E[max(0, e)] =
 * ss / sqrt(2 pi)). */
Test(streak_tails, a_length_read_off_its_square_has_the_rms_of_its_model)
{
    using streak_internal::square_root_rms;
    for (double ss : {0.02, 0.3, 1.0, 4.0})
        for (double lp : {0.0, 0.05, 0.2, 0.5, 0.8, 1.0, 1.5, 3.0, 10.0}) {
            const int n = 400000;
            const double h = 24.0 * ss / n;
            double acc = 0.0, w = 0.0;
            for (int i = 0; i < n; i++) {
                const double e = -12.0 * ss + (i + 0.5) * h, ph = std::exp(-0.5 * e * e / (ss * ss));
                const double l = std::sqrt(std::max(0.0, lp * lp + e));
                acc += (l - lp) * (l - lp) * ph;
                w += ph;
            }
            const double brute = std::sqrt(acc / w), got = square_root_rms(lp, ss);
            cr_expect_float_eq(got, brute, 1e-6 * brute, "Lp %g, ss %g: %.9g, summed over e %.9g", lp, ss, got, brute);
        }
    const double z = square_root_rms(0.0, 0.5), z0 = std::sqrt(0.5 / std::sqrt(2.0 * M_PI));
    cr_expect_float_eq(z, z0, 1e-9 * z0, "Lp 0: %.12g, sqrt(ss / sqrt(2 pi)) %.12g", z, z0);
    for (double lp : {30.0, 300.0, 3000.0}) {
        const double ss = 0.5, lin = ss / (2.0 * lp), got = square_root_rms(lp, ss);
        /* the next term of the expansion: 15 ss^2 / (16 lp^4) of it */
        cr_expect_float_eq(got, lin, 2.0 * ss * ss / std::pow(lp, 4.0) * lin + 1e-12 * lin, "Lp %g: %.12g, ss / 2 Lp %.12g", lp,
                           got, lin);
    }
    cr_expect_eq(square_root_rms(1.0, 0.0), 0.0);
}
