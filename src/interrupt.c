/* interrupt.c: a run stopped by a signal (interrupt.h).  The handlers may
 * use only async-signal-safe calls: the messages' fixed parts are made
 * when the run arms them, the band count is a sig_atomic_t written out
 * digit by digit, a fit's handler ends the process by re-raising the
 * signal with its default action, and a deferred one only notes it. */
#include "interrupt.h"

#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static const int stop_signals[] = {SIGINT, SIGTERM, SIGHUP};
enum { NSIG_STOP = sizeof stop_signals / sizeof stop_signals[0] };

static struct sigaction before[NSIG_STOP];
static int armed;
static char tail[1200];   /* a fit's " bands: they are kept in ...\n", a deferred run's "svbrdf synth: " */
static char lock[PATH_MAX];   /* the fit's lock file, or "" */
static volatile sig_atomic_t bands_done, bands_total, newline, noted;

static void put(const char *s, size_t n)
{
    while (n > 0) {
        ssize_t w = write(STDERR_FILENO, s, n);
        if (w <= 0)
            return;
        s += w;
        n -= (size_t)w;
    }
}

static void put_str(const char *s)
{
    put(s, strlen(s));
}

static void put_int(long v)
{
    char d[24];
    int k = sizeof d;
    do {
        d[--k] = (char)('0' + v % 10);
        v /= 10;
    } while (v > 0 && k > 0);
    put(d + k, sizeof d - (size_t)k);
}

const char *sv_interrupt_name(int sig)
{
    return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP";
}

static void on_stop(int sig)
{
    if (newline)
        put_str("\n");
    put_str("svbrdf fit: interrupted by ");
    put_str(sv_interrupt_name(sig));
    if (bands_done > 0) {
        put_str(" after ");
        put_int(bands_done);
        put_str(" of ");
        put_int(bands_total);
        put_str(tail);
    } else if (bands_total == 1) {   /* nothing kept that a resume would save */
        put_str(" before its one band was done\n");
    } else {
        put_str(" before the first of its ");
        put_int(bands_total);
        put_str(" bands was done\n");
    }
    if (lock[0])   /* as sv_outlock_release: removed while still held */
        unlink(lock);
    signal(sig, SIG_DFL);
    raise(sig);
}

/* HANDLER on every stopping signal the caller does not ignore (nohup's
 * SIGHUP, a script's background job's SIGINT stay ignored), the caller's
 * actions kept for sv_interrupt_disarm */
static void install(void (*handler)(int))
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sa.sa_flags = SA_RESTART;   /* a deferred stop returns into reads and writes */
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < NSIG_STOP; i++)
        sigaddset(&sa.sa_mask, stop_signals[i]);   /* one message, not one a signal */
    for (int i = 0; i < NSIG_STOP; i++) {
        sigaction(stop_signals[i], NULL, &before[i]);
        if (before[i].sa_handler != SIG_IGN)
            sigaction(stop_signals[i], &sa, NULL);
    }
    armed = 1;
}

void sv_interrupt_arm(const char *kept, int total, int newline_first, const char *lock_file)
{
    /* a name cut short could be another file's: then none */
    if (!lock_file || snprintf(lock, sizeof lock, "%s", lock_file) >= (int)sizeof lock)
        lock[0] = '\0';
    snprintf(tail, sizeof tail,
             " bands: they are kept in %s; the same command with --resume fits only the rest\n", kept);
    bands_done = 0;
    bands_total = total;
    newline = newline_first;
    install(on_stop);
}

static void on_note(int sig)
{
    for (int i = 0; i < NSIG_STOP; i++)   /* the next one acts at once */
        sigaction(stop_signals[i], &before[i], NULL);
    if (newline)
        put_str("\n");
    put_str(tail);
    put_str(sv_interrupt_name(sig));
    put_str(": stopping after this band (the same signal again: at once)\n");
    noted = sig;
}

void sv_interrupt_arm_deferred(const char *what, int newline_first)
{
    snprintf(tail, sizeof tail, "svbrdf %s: ", what);
    newline = newline_first;
    noted = 0;
    install(on_note);
}

int sv_interrupt_pending(void)
{
    return noted;
}

void sv_interrupt_end(int sig)
{
    sv_interrupt_disarm();
    signal(sig, SIG_DFL);
    raise(sig);
}

void sv_interrupt_bands(int k)
{
    bands_done = k;
}

void sv_interrupt_disarm(void)
{
    if (!armed)
        return;
    for (int i = 0; i < NSIG_STOP; i++)
        sigaction(stop_signals[i], &before[i], NULL);
    armed = 0;
}
