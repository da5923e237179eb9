/* number.c — decimal number parser (see number.h). The grammar is checked here, the conversion
 * is strtod's (correct rounding) on a NUL-terminated copy in a buffer on the stack. */
#include "number.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* Does s[0..len) spell a YAML or C infinity or NaN ("+.inf", ".NaN", "-inf", "nan")? */
static int special_word(const char *s, size_t len)
{
    size_t i = (len > 0 && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
    static const char *const words[] = {".inf", ".nan", "inf", "nan", "infinity", NULL};
    for (int k = 0; words[k]; k++) {
        size_t n = strlen(words[k]);
        if (len - i == n && strncasecmp(s + i, words[k], n) == 0) return 1;
    }
    return 0;
}

num_status num_parse(const char *s, size_t len, double *out)
{
    if (!s || len == 0) return NUM_EMPTY;
    if (len > NUM_MAX_LEN) return NUM_TOO_LONG;
    if (special_word(s, len)) return NUM_NOT_FINITE;
    size_t i = 0;
    if (s[i] == '+' || s[i] == '-') i++;
    size_t int_digits = 0, frac_digits = 0;
    int nonzero = 0;
    while (i < len && is_digit(s[i])) nonzero |= s[i++] != '0', int_digits++;
    if (i < len && s[i] == '.') {
        i++;
        while (i < len && is_digit(s[i])) nonzero |= s[i++] != '0', frac_digits++;
    }
    if (int_digits + frac_digits == 0) return NUM_SYNTAX;
    if (i < len && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        if (i < len && (s[i] == '+' || s[i] == '-')) i++;
        size_t exp_digits = 0;
        while (i < len && is_digit(s[i])) i++, exp_digits++;
        if (exp_digits == 0) return NUM_SYNTAX;
    }
    if (i != len) return NUM_SYNTAX;
    char buf[NUM_MAX_LEN + 1];
    memcpy(buf, s, len);
    buf[len] = 0;
    double v = strtod(buf, NULL);
    if (isinf(v)) return NUM_TOO_LARGE;
    if (nonzero && !(fabs(v) >= DBL_MIN)) return NUM_SUBNORMAL; /* subnormal, or rounded to 0 */
    *out = v;
    return NUM_OK;
}

num_status num_parse_str(const char *s, double *out) { return num_parse(s, s ? strlen(s) : 0, out); }

const char *num_reason(num_status st)
{
    switch (st) {
    case NUM_OK: return "is a number";
    case NUM_EMPTY: return "is empty (expected a number)";
    case NUM_SYNTAX: return "is not a number";
    case NUM_NOT_FINITE: return "is not a finite number";
    case NUM_TOO_LARGE: return "is too large (beyond 1.8e308, the largest double)";
    case NUM_SUBNORMAL: return "is too small (subnormal: nonzero magnitudes below 2.2e-308 are refused)";
    case NUM_TOO_LONG: return "is too long (more than 4096 characters)";
    }
    return "is not a number";
}
