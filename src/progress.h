/* progress.h: a long run's progress on stderr, the same for every command.
 * On a terminal one line, rewritten in place as the work advances and
 * ended when it is done; elsewhere (a log file, a pipe) the same line
 * written whole, at most every sv_progress_every seconds, none
 * when the work is done (the command's summary says that).  Nothing with
 * sv_quiet. */
#ifndef SV_PROGRESS_H
#define SV_PROGRESS_H

/* Where stderr is not a terminal, a line at most every this many seconds
 * (--progress); 0: none. */
extern double sv_progress_every;

typedef struct {
    double t0;     /* when the work began */
    double last;   /* when a line was last written (t0 before any) */
    int tty;       /* stderr is a terminal */
    int shown;     /* a line was written */
} sv_progress;

void sv_progress_begin(sv_progress *p);

/* "WHAT STEP/STEPS, DONE/TOTAL UNITS (P%), R RATE_UNIT, S s left": say
 * "fit: band", "pixels", "px/s". */
void sv_progress_update(sv_progress *p, const char *what, int step, int steps, long long done, long long total,
                        const char *units, const char *rate_unit);

/* 1 where a terminal line is on screen (a warning ends it first). */
int sv_progress_on_screen(const sv_progress *p);

#endif
