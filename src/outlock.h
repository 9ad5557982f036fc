/* outlock.h: one run at a time writes an output folder.  Two fits into
 * the same folder would write the same .partial files and clear each
 * other's band files (src/checkpoint.h), and leave maps that are neither
 * run's, without a word; the second is refused instead, naming the first.
 * The lock is <folder>/.svbrdf-lock, held by flock(2) on an open file, so
 * a run that is killed holds it no longer; the file says who holds it. */
#ifndef SV_OUTLOCK_H
#define SV_OUTLOCK_H

typedef struct sv_outlock sv_outlock;

/* FOLDER (which exists) for this process, running WHAT ("svbrdf fit");
 * NULL and an error naming the run that holds it ("output folder 'out' is
 * being written by another run (svbrdf fit, pid 4242) ..."). */
sv_outlock *sv_outlock_take(const char *folder, const char *what);

/* For a dry run: 0 where FOLDER is free (or does not exist yet), -1 and
 * the same error where a run holds it; makes no file. */
int sv_outlock_check(const char *folder);

/* The lock's file, for a signal handler to remove (src/interrupt.h). */
const char *sv_outlock_file(const sv_outlock *lock);

/* The lock let go and its file removed; NULL is fine. */
void sv_outlock_release(sv_outlock *lock);

#endif
