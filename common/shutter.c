/* shutter.c — the shutter curve as a piecewise-linear weight and its inverse CDF.
 *
 * Over a segment [t0, t1] with weights w0, w1 the weight is w(x) = w0 + (w1 − w0) x / h,
 * h = t1 − t0, and its integral from t0 is w0 x + (w1 − w0) x² / (2h). Inverting it for a mass m
 * is a quadratic; the root is taken in the cancellation-free form x = 2m / (w0 + sqrt(w0² +
 * 2 (w1 − w0) m / h)) (Numerical Recipes, 3rd ed., eq. 5.6.4), which also covers w0 = 0 and
 * w1 = w0.
 */
#include "shutter.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The public numbering, pinned: each constant has the number its table gives it (and the tables
 * run 0, 1, ...: the scene parser's word lists are indexed by them). */
#define SHUTTER_PIN_(c, n, name) _Static_assert((c) == (n), #c " is numbered " #n " (include/breakshot/breakshot.h)");
SHUTTER_CURVES(SHUTTER_PIN_)
SHUTTER_DIRECTIONS(SHUTTER_PIN_)

const char *shutter_curve_name(bs_shutter_curve kind)
{
#define SHUTTER_NAME_(c, n, name) \
    if ((int)kind == (n)) return name;
    SHUTTER_CURVES(SHUTTER_NAME_)
    return "box";
}

/* Weight of curve c at tau (linear interpolation of the points, 0 outside). */
static double points_weight(const shutter_curve *c, double tau)
{
    if (tau < c->t[0] || tau > c->t[c->npoints - 1]) return 0.0;
    for (int i = 0; i + 1 < c->npoints; i++)
        if (tau <= c->t[i + 1]) {
            double h = c->t[i + 1] - c->t[i];
            return c->w[i] + (c->w[i + 1] - c->w[i]) * (tau - c->t[i]) / h;
        }
    return c->w[c->npoints - 1];
}

int shutter_map_make(const shutter_curve *c, double S, shutter_map *m, char *err, size_t errlen)
{
    memset(m, 0, sizeof *m);
    m->S = S;
    if (c->kind == BS_SHUTTER_BOX || !(S > 0.0)) {
        m->box = 1;
        return 0;
    }
    if (c->kind == BS_SHUTTER_TRAPEZOID) {
        double a = c->ramp_open, b = c->ramp_close;
        if (a + b > S * (1.0 + 1e-12)) {
            snprintf(err, errlen,
                     "camera.shutter_curve: the ramps (open %g s + close %g s) are longer than the exposure %g s", a,
                     b, S);
            return -1;
        }
        int n = 0;
        m->t[0] = 0.0;
        m->w[0] = a > 0.0 ? 0.0 : 1.0;
        if (a > 0.0) {
            n++;
            m->t[n] = a;
            m->w[n] = 1.0;
        }
        if (S - b > m->t[n]) {
            n++;
            m->t[n] = S - b;
            m->w[n] = 1.0;
        }
        if (b > 0.0) {
            n++;
            m->t[n] = S;
            m->w[n] = 0.0;
        } else if (m->t[n] < S) {
            n++;
            m->t[n] = S;
            m->w[n] = 1.0;
        }
        m->n = n;
    } else {
        /* the knots: 0, every point strictly inside (0, S), S */
        int n = 0;
        m->t[0] = 0.0;
        m->w[0] = points_weight(c, 0.0);
        for (int i = 0; i < c->npoints; i++)
            if (c->t[i] > 0.0 && c->t[i] < S) {
                n++;
                m->t[n] = c->t[i];
                m->w[n] = c->w[i];
            }
        n++;
        m->t[n] = S;
        m->w[n] = points_weight(c, S);
        m->n = n;
        /* a point list that starts inside a segment: the weight just after 0 and just before
         * the first point is the interpolation, which points_weight(0) already gave */
    }
    m->cum[0] = 0.0;
    for (int i = 0; i < m->n; i++)
        m->cum[i + 1] = m->cum[i] + 0.5 * (m->w[i] + m->w[i + 1]) * (m->t[i + 1] - m->t[i]);
    double total = m->cum[m->n];
    if (!(total > 0.0)) {
        snprintf(err, errlen, "camera.shutter_curve: no weight inside the exposure [0, %g s)", S);
        return -1;
    }
    for (int i = 0; i <= m->n; i++) m->cum[i] /= total;
    for (int i = 0; i <= m->n; i++) m->w[i] /= total;
    return 0;
}

double shutter_map_time(const shutter_map *m, double u)
{
    if (m->box) return u * m->S;
    int i = 0;
    while (i + 1 < m->n && u >= m->cum[i + 1]) i++;
    double h = m->t[i + 1] - m->t[i];
    double mass = u - m->cum[i];
    double w0 = m->w[i], w1 = m->w[i + 1];
    double disc = w0 * w0 + 2.0 * (w1 - w0) * mass / h;
    double den = w0 + sqrt(disc > 0.0 ? disc : 0.0);
    double x = den > 0.0 ? 2.0 * mass / den : 0.0;
    if (x > h) x = h;
    double tau = m->t[i] + x;
    /* [0, S): never the closing instant itself */
    if (!(tau < m->S)) tau = nextafter(m->S, 0.0);
    return tau;
}

double shutter_map_density(const shutter_map *m, double tau)
{
    if (m->box) return m->S > 0.0 ? 1.0 / m->S : 0.0;
    if (tau < 0.0 || tau > m->S) return 0.0;
    for (int i = 0; i < m->n; i++)
        if (tau <= m->t[i + 1]) {
            double h = m->t[i + 1] - m->t[i];
            return m->w[i] + (m->w[i + 1] - m->w[i]) * (tau - m->t[i]) / h;
        }
    return 0.0;
}
