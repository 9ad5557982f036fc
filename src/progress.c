/* progress.c: see progress.h. */
#include "progress.h"
#include "clock.h"
#include "msg.h"

#include <stdio.h>
#include <unistd.h>

double sv_progress_every = 30;

void sv_progress_begin(sv_progress *p)
{
    p->t0 = p->last = sv_now();
    p->tty = isatty(2);
    p->shown = 0;
}

void sv_progress_update(sv_progress *p, const char *what, int step, int steps, long long done, long long total,
                        const char *units, const char *rate_unit)
{
    const double now = sv_now(), el = now - p->t0, rate = el > 0 ? done / el : 0;
    const int final = done >= total;
    if (sv_quiet || (!p->tty && (sv_progress_every <= 0 || final || now - p->last < sv_progress_every)))
        return;
    p->last = now;
    p->shown = 1;
    fprintf(stderr, "%s%s %d/%d, %lld/%lld %s (%d%%), %.0f %s, %.0f s left%s", p->tty ? "\r" : "", what, step,
            steps, done, total, units, total > 0 ? (int)(100.0 * done / total) : 100, rate, rate_unit,
            rate > 0 ? (total - done) / rate : 0.0, p->tty ? "   " : "\n");
    if (p->tty && final)
        fputc('\n', stderr);
}

int sv_progress_on_screen(const sv_progress *p)
{
    return p->tty && p->shown && !sv_quiet;
}
