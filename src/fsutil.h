/* fsutil.h: small file-system helpers. */
#ifndef SV_FSUTIL_H
#define SV_FSUTIL_H

#include <stddef.h>
#include <stdio.h>

/* mkdir -p; then proves the folder is writable by creating and removing a
 * probe file, so an unwritable output folder stops a run before any work. */
int sv_make_output_dir(const char *dir);
/* What sv_make_output_dir would find, creating and writing nothing: 0 when
 * DIR is a writable folder, or could be made in the nearest of its parents
 * that exists (a writable folder); -1 with the reason. */
int sv_check_output_dir(const char *dir);
/* Writes text to path through "<path>.partial" and a rename. */
int sv_write_file_atomic(const char *path, const char *text);
/* The same for n bytes of data. */
int sv_write_bytes_atomic(const char *path, const void *data, size_t n);
/* "<path>.partial", malloc'ed, where a file is written before it is
 * renamed onto path (sv_commit_partial), so that no half-written file ever
 * carries the final name; NULL with a message. */
char *sv_partial_path(const char *path);
/* Renames partial onto path; where that fails, removes partial and returns
 * -1 with a message naming both. */
int sv_commit_partial(const char *partial, const char *path);
/* A file opened for writing at sv_partial_path(path), its name in
 * *partial (malloc'ed); NULL with a message. */
FILE *sv_open_partial(const char *path, char **partial);
/* Closes f and, where the writes went well (ok) and so does the close,
 * renames partial onto path; else removes partial, with a message.  Frees
 * partial; 0 or -1. */
int sv_close_partial(FILE *f, int ok, char *partial, const char *path);
/* "dir/name" into buf. */
const char *sv_join(char *buf, size_t n, const char *dir, const char *name);
/* PATH as it reads from any folder, into buf: absolute, without "." and
 * ".." (realpath), or PATH itself where that fails; buf holds PATH_MAX. */
const char *sv_shown_path(char *buf, size_t n, const char *path);
/* A whole file (under 64 MiB), malloc'ed and NUL-terminated, its length in
 * *len when len is not NULL (binary files too); NULL with a message naming it. */
char *sv_read_file(const char *path, size_t *len);

#endif
