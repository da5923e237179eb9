/* status.h — the return codes of the internal modules, the negatives of the public bs_status
 * (include/breakshot/breakshot.h): 0 success, ST_INPUT bad input, ST_NOMEM memory ran out,
 * ST_IO a file could not be read or written, ST_LIMIT a cap stopped the work. Functions that
 * return -1 on any failure keep doing so where nothing finer is known (-1 is ST_INPUT).
 */
#ifndef BREAKSHOT_STATUS_H
#define BREAKSHOT_STATUS_H

#define ST_OK 0
#define ST_INPUT (-1)
#define ST_NOMEM (-2)
#define ST_IO (-3)
#define ST_LIMIT (-4)
#define ST_UNSUPPORTED (-5)
#define ST_CANCELLED (-6) /* the caller asked the work to stop (a render's cancel flag) */

#endif
