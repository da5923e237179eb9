/* number.h — the project's one parser of decimal numbers (scene values, trajectory fields,
 * command-line options), so that every input gets the same exact reasons.
 *
 * Accepted: an optional sign, digits with an optional fraction (or a fraction alone), an optional
 * exponent: [+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?  (YAML 1.2 core schema floats and
 * integers in decimal; no hex, no "inf"/"nan" words, no spaces). The value is the correctly
 * rounded double (strtod). A value whose magnitude is nonzero but below DBL_MIN (2.2e-308) is
 * refused: subnormals carry fewer significant bits and are not a physical quantity anywhere in
 * the project; neither is a magnitude that rounds to zero or beyond DBL_MAX. The text has no
 * length limit other than NUM_MAX_LEN, so a long but valid number is parsed, never cut.
 */
#ifndef BREAKSHOT_NUMBER_H
#define BREAKSHOT_NUMBER_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Longest number text accepted, characters (a double needs at most 17 significant digits; the
 * limit only bounds the work on hostile input, it is far above any real number's length). */
#define NUM_MAX_LEN 4096

typedef enum {
    NUM_OK = 0,
    NUM_EMPTY,     /* no text */
    NUM_SYNTAX,    /* not a decimal number */
    NUM_NOT_FINITE,/* .inf/.nan (YAML), inf/nan (C): a number, just not a finite one */
    NUM_TOO_LARGE, /* magnitude beyond DBL_MAX (1.8e308) */
    NUM_SUBNORMAL, /* nonzero magnitude below DBL_MIN (2.2e-308): subnormal or rounds to zero */
    NUM_TOO_LONG   /* more than NUM_MAX_LEN characters */
} num_status;

/* Parse s[0..len) (need not be NUL-terminated) into *out. Returns NUM_OK or the reason. */
num_status num_parse(const char *s, size_t len, double *out);

/* Parse a NUL-terminated string. */
num_status num_parse_str(const char *s, double *out);

/* The reason as words, e.g. "is too small (subnormal: nonzero magnitudes below 2.2e-308 are
 * refused)"; fits "'TEXT' <reason>". */
const char *num_reason(num_status st);

#ifdef __cplusplus
}
#endif

#endif
