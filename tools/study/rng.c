/* rng.c — the study's counter-based random numbers and the text of a number.
 *
 * Job j's k-th draw is a pure function of (seed, j, k): no generator state is shared between
 * jobs, threads or ranks, so any job can be recomputed alone and in any order. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "study.h"

/* The draws are common/rng.h's SplitMix64 (the project's one; Steele, Lea and Flood 2014) as a
 * hash: S_j = H(H(seed) ^ j), U = (H(S_j + k * golden) >> 11) * 2^-53, with H(x) the finaliser of
 * x + golden (splitmix64_hash). */
double st_uniform01(uint64_t seed, uint64_t job, uint64_t k)
{
    uint64_t state = splitmix64_hash(splitmix64_hash(seed) ^ job);
    uint64_t x = splitmix64_hash(state + k * SPLITMIX64_GAMMA);
    return (double)(x >> 11) * 0x1.0p-53;
}

/* The shortest of %.15g, %.16g, %.17g that reads back to v (17 digits always do; 15 give the
 * short form of short decimals such as 0.25).
 *
 * Faster, same text. (1) Unless v is a power of two (or 0, inf, NaN), if 16 digits do not read
 * back then 15 cannot either: the 16-digit text is the 16-digit decimal nearest v, so no farther
 * from v than the 15-digit one, and the decimals that read back to v form an interval centred on
 * v except at a power of two, where the gap below is half the gap above. (2) One conversion to 17
 * digits (%.16e) gives the 16- and 15-digit texts by rounding its digits, except where the digits
 * cut off are "5" (16) or "50" (15): the exact value's tail may then lie on either side of the
 * half, and printf itself is asked. glibc's conversions of a double cost some 200 ns each and
 * strtod some 60 ns; a study formats five numbers a job. */

/* The %.{p}g text of the decimal digits d[0..p) times 10^x (d[0] != 0), with a sign. */
static void g_text(int neg, const char *d, int p, int x, char *out)
{
    int last = p - 1;
    char *w = out;
    if (neg) *w++ = '-';
    if (x < -4 || x >= p) {
        while (last > 0 && d[last] == '0') last--;
        *w++ = d[0];
        if (last > 0) {
            *w++ = '.';
            for (int i = 1; i <= last; i++) *w++ = d[i];
        }
        *w++ = 'e';
        *w++ = x < 0 ? '-' : '+';
        int ax = x < 0 ? -x : x;
        if (ax >= 100) *w++ = (char)('0' + ax / 100);
        *w++ = (char)('0' + ax / 10 % 10);
        *w++ = (char)('0' + ax % 10);
    } else if (x >= 0) {
        while (last > x && d[last] == '0') last--;
        for (int i = 0; i <= x; i++) *w++ = d[i];
        if (last > x) {
            *w++ = '.';
            for (int i = x + 1; i <= last; i++) *w++ = d[i];
        }
    } else {
        while (last > 0 && d[last] == '0') last--;
        *w++ = '0';
        *w++ = '.';
        for (int i = 0; i < -x - 1; i++) *w++ = '0';
        for (int i = 0; i <= last; i++) *w++ = d[i];
    }
    *w = 0;
}

/* %.{p}g of v (p = 15 or 16) from its 17 digits d and exponent x; printf's own where the cut is
 * too close to a half to round the digits. */
static void g_round(double v, int neg, const char *d17, int x, int p, char *out, size_t cap)
{
    int cut = p == 16 ? d17[16] - '0' : 10 * (d17[15] - '0') + (d17[16] - '0');
    int half = p == 16 ? 5 : 50;
    if (cut == half) {
        snprintf(out, cap, "%.*g", p, v);
        return;
    }
    char d[17];
    memcpy(d, d17, (size_t)p);
    if (cut > half) {
        int i = p - 1;
        while (i >= 0 && d[i] == '9') d[i--] = '0';
        if (i < 0) {
            d[0] = '1'; /* 9.99...9 -> 10.0...0: one more digit before the point */
            x++;
        } else {
            d[i]++;
        }
    }
    g_text(neg, d, p, x, out);
}

void st_format_double(double v, char *buf, size_t cap)
{
    int e;
    double m = frexp(v, &e);
    if (isfinite(v) && v != 0 && fabs(m) != 0.5 && cap >= 32) {
        char t[40], d[17];
        snprintf(t, sizeof t, "%.16e", v); /* [-]D.DDDDDDDDDDDDDDDDe[+-]XX */
        int neg = t[0] == '-';
        const char *q = t + neg;
        d[0] = q[0];
        memcpy(d + 1, q + 2, 16);
        int x = atoi(q + 19);
        g_round(v, neg, d, x, 16, buf, cap);
        if (strtod(buf, NULL) != v) {
            g_text(neg, d, 17, x, buf);
            return;
        }
        char b15[32];
        g_round(v, neg, d, x, 15, b15, sizeof b15);
        if (strtod(b15, NULL) == v) memcpy(buf, b15, strlen(b15) + 1);
        return;
    }
    for (int p = 15; p < 17; p++) {
        snprintf(buf, cap, "%.*g", p, v);
        if (strtod(buf, NULL) == v) return;
    }
    snprintf(buf, cap, "%.17g", v);
}

