/* fileio.h — atomic output files and small I/O helpers.
 *
 * Every program writes its outputs through these: the data goes to a temporary file in the same
 * folder (keeping the extension, so that format-by-extension writers such as OpenImageIO still
 * work), and only a complete file is renamed over the destination. A failed or interrupted run
 * therefore never leaves a half-written file and never destroys the file the user had. Temporary
 * files are registered so that SIGINT/SIGTERM remove them before the program dies.
 */
#ifndef BREAKSHOT_FILEIO_H
#define BREAKSHOT_FILEIO_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif


/* Name of a temporary sibling of `path` ("dir/.name.tmp-PID.ext"); malloc'd, caller frees.
 * It is registered for removal on SIGINT/SIGTERM until fileio_release() or commit. */
char *fileio_temp_name(const char *path);

/* Rename tmp over path (atomic on POSIX); returns 0 or -1 with a message in err. */
int fileio_commit(const char *tmp, const char *path, char *err, size_t errlen);

/* Commit several outputs together: rename tmps[i] over paths[i] for every i, or — if any
 * temporary file is missing — none of them (all temporaries are then removed). Renames are
 * atomic one by one; the set is committed only after every file was written completely.
 * Returns 0 or -1 with a message in err. */
int fileio_commit_all(char *const *tmps, const char *const *paths, int n, char *err, size_t errlen);

/* Write n outputs, all or none: each through ONE temporary sibling (fileio_temp_name) that
 * write(ctx, k, tmp, why, whylen) fills (it returns 0, or a negative status with the reason in
 * why), then every temporary is renamed over its path (fileio_commit_all). On a failure of
 * output k no destination changes and err says "PATH: not written (WHY)". Every path's folder
 * is checked first (fileio_check_writable): one that does not exist or cannot take files is
 * ST_IO with the message naming it, before anything is written. Returns 0, the writer's status,
 * ST_IO (a folder as above, or a rename failed) or ST_NOMEM. This is the one place of the sequence
 * "temporary file, write, commit all" (trajectories, images, streak reports). */
typedef int (*fileio_write_fn)(void *ctx, int k, const char *tmp, char *why, size_t whylen);
int fileio_write_all(const char *const *paths, int n, fileio_write_fn write, void *ctx, char *err, size_t errlen);

/* The same for text outputs: write(ctx, k, fp) prints output k on an open stream (0, or -1 with
 * errno set); the stream is flushed and closed and checked here. */
typedef int (*fileio_stream_fn)(void *ctx, int k, FILE *fp);
int fileio_write_all_streams(const char *const *paths, int n, fileio_stream_fn write, void *ctx, char *err,
                             size_t errlen);

/* Can a file be created in the folder of path? 0, or ST_IO with a message naming the folder
 * ("PATH: no such folder: DIR", "PATH: cannot create files in DIR: ...") or saying that path
 * is itself a folder. */
int fileio_check_writable(const char *path, char *err, size_t errlen);

/* Write n bytes to path (created or truncated, mode 0666 & ~umask), every write() and the close()
 * checked: the one place where encoded bytes (images, GIFs) reach a file. On failure path is
 * removed and err holds the system's reason ("No space left on device"). 0 or ST_IO. */
int fileio_write_bytes(const char *path, const void *data, size_t n, char *err, size_t errlen);

/* Remove tmp (if it exists) and forget it. */
void fileio_discard(const char *tmp);

/* Install the SIGINT/SIGTERM handler that removes registered temporary files. */
void fileio_install_signal_cleanup(void);

/* ---- inputs -------------------------------------------------------------------------------- */

/* Open an input file for reading without ever blocking: open(O_RDONLY | O_NONBLOCK), then fstat;
 * only a regular file is accepted (a FIFO, a device, a socket or a folder is refused with a
 * message naming it and what it is, so that no program hangs on one), then O_NONBLOCK is cleared.
 * `what` names the input in the message ("scene", "trajectory", "image"). Returns the descriptor,
 * or with "PATH: ..." in err ST_IO (cannot open or stat) or ST_INPUT (not a regular file). */
int fileio_open_input(const char *path, const char *what, char *err, size_t errlen);

/* Check that path could be opened as an input as above, and close it again (for readers that
 * open the file themselves, such as OpenImageIO). 0, or ST_IO / ST_INPUT with a message. */
int fileio_check_input(const char *path, const char *what, char *err, size_t errlen);

/* Read a whole input file (opened as above) of at most max bytes into a malloc'd buffer with a
 * NUL after the data (caller frees *data). Returns 0, ST_IO (cannot open or
 * read), ST_INPUT (not a regular file, larger than max) with a message, or ST_NOMEM (common/status.h). */
int fileio_read_input(const char *path, const char *what, size_t max, char **data, size_t *len, char *err,
                      size_t errlen);

/* Lower-case extension of path without the dot ("" if none); points into path. */
const char *fileio_ext(const char *path);

#ifdef __cplusplus
}
#endif

#endif
