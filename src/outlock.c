/* outlock.c: the output folder's lock (outlock.h).  The file is removed
 * when the run ends, so a run that opened it just before may lock a file
 * no longer there: after taking the lock, the path must still name the
 * file locked, else it is taken again on the new one. */
#include "outlock.h"
#include "msg.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

struct sv_outlock {
    int fd;
    char path[PATH_MAX];
};

static void lock_path(const char *folder, char *out, size_t n)
{
    snprintf(out, n, "%s/.svbrdf-lock", folder);
}

/* The error for FOLDER held, with what FD's file says of its holder. */
static int refuse_held(const char *folder, int fd)
{
    char who[160] = "";
    ssize_t n = pread(fd, who, sizeof who - 1, 0);
    who[n > 0 ? n : 0] = '\0';
    who[strcspn(who, "\n")] = '\0';
    return sv_error("output folder '%s' is being written by another run%s%s%s: wait for it to end, or "
                    "give this one another folder (--out)",
                    folder, who[0] ? " (" : "", who, who[0] ? ")" : "");
}

sv_outlock *sv_outlock_take(const char *folder, const char *what)
{
    sv_outlock *l = calloc(1, sizeof *l);
    if (!l) {
        sv_error("out of memory");
        return NULL;
    }
    lock_path(folder, l->path, sizeof l->path);
    for (int tries = 0; tries < 8; tries++) {
        struct stat held, named;
        if ((l->fd = open(l->path, O_RDWR | O_CREAT | O_CLOEXEC, 0644)) < 0) {
            sv_error("cannot create '%s': %s", l->path, strerror(errno));
            break;
        }
        if (flock(l->fd, LOCK_EX | LOCK_NB) != 0) {
            if (errno == EWOULDBLOCK) {
                refuse_held(folder, l->fd);
                break;
            }
            /* a file system without locks (some network or FUSE mounts)
             * is no reason to refuse the run: it goes on unguarded */
            sv_warn("cannot lock '%s' (%s): another run writing into '%s' at the same time would not "
                    "be noticed", l->path, strerror(errno), folder);
            return l;
        }
        if (fstat(l->fd, &held) == 0 && stat(l->path, &named) == 0 && held.st_ino == named.st_ino &&
            held.st_dev == named.st_dev) {
            char who[160];
            int n = snprintf(who, sizeof who, "%s, pid %ld\n", what, (long)getpid());
            /* who holds it, for the message of a run refused; the lock
             * holds without it */
            if (ftruncate(l->fd, 0) != 0 || pwrite(l->fd, who, (size_t)n, 0) != n)
                sv_warn("cannot write '%s': %s", l->path, strerror(errno));
            return l;
        }
        close(l->fd);   /* the file was removed by the run that held it: again */
        l->fd = -1;
    }
    if (l->fd >= 0)
        close(l->fd);
    free(l);
    return NULL;
}

int sv_outlock_check(const char *folder)
{
    char path[PATH_MAX];
    int fd, rc = 0;
    lock_path(folder, path, sizeof path);
    if ((fd = open(path, O_RDONLY | O_CLOEXEC)) < 0)
        return 0;   /* no run has it (or no folder yet) */
    if (flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK)
        rc = refuse_held(folder, fd);
    close(fd);   /* a lock taken to look is let go with the file */
    return rc;
}

const char *sv_outlock_file(const sv_outlock *l)
{
    return l->path;
}

void sv_outlock_release(sv_outlock *l)
{
    if (!l)
        return;
    unlink(l->path);   /* while still locked: a run waiting finds it gone and starts afresh */
    close(l->fd);
    free(l);
}
