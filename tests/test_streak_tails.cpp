/* test_streak_tails.cpp — the profile's 3-sigma interval over a column-variance scale estimated from
 * few columns (issue 19, item 2): t_sigma_factor, t_nu^-1(Phi(3)) / 3, against the closed forms of
 * Student's t quantile at nu = 1 (Cauchy: tan(pi (p - 1/2))), nu = 2 ((2p - 1) / sqrt(2 p (1 - p)))
 * and nu = 4 (4 p (1 - p) = a: t = 2 sqrt(q - 1), q = cos(acos(sqrt a) / 3) / sqrt a), and the
 * Cornish-Fisher expansion at large nu (Abramowitz & Stegun 26.7.5). */
#include <criterion/criterion.h>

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
