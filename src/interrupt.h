/* interrupt.h: what a run does when it is stopped by Ctrl-C or a kill
 * (SIGINT, SIGTERM, SIGHUP), where the signal alone would end it without
 * a word.  Two ways, one a run:
 * - a fit ends at once, saying how many bands are kept and that --resume
 *   fits only the rest; nothing is flushed or renamed on the way, which
 *   the band files and the .partial names make safe (src/checkpoint.h);
 * - a synth, which has nothing to resume, notes the signal and stops at
 *   its next band, through its own failure path, which removes its
 *   unfinished .partial files and its lock (sv_interrupt_arm_deferred).
 * Either way the process ends by that signal (status 128 + its number), as
 * the shell and a batch system expect. */
#ifndef SV_INTERRUPT_H
#define SV_INTERRUPT_H

/* From now on a stopping signal writes "svbrdf fit: interrupted by SIGINT
 * after K of TOTAL bands: they are kept in KEPT; the same command with
 * --resume fits only the rest" (or, before the first band is stored,
 * "... before the first of its TOTAL bands was done") on stderr, after a
 * newline where NEWLINE_FIRST (a progress line on a terminal), and removes
 * LOCK_FILE (the output folder's lock, still held: src/outlock.h; NULL:
 * none) before the process ends. */
void sv_interrupt_arm(const char *kept, int total, int newline_first, const char *lock_file);

/* K bands are now stored (the count the message gives). */
void sv_interrupt_bands(int k);

/* From now on a stopping signal is only noted (sv_interrupt_pending) and
 * said ("svbrdf WHAT: SIGINT: stopping after this band (the same signal
 * again: at once)", after a newline where NEWLINE_FIRST); the caller's
 * actions come back with it, so a second one ends the process at once. */
void sv_interrupt_arm_deferred(const char *what, int newline_first);

/* The number of the signal noted since sv_interrupt_arm_deferred, or 0. */
int sv_interrupt_pending(void);

/* "SIGINT", "SIGTERM" or "SIGHUP". */
const char *sv_interrupt_name(int sig);

/* The process ended by SIG, with its default action (sv_interrupt_pending's
 * signal, once the run has cleaned up); no return. */
void sv_interrupt_end(int sig);

/* The signals' default actions again (the run ended, either way). */
void sv_interrupt_disarm(void);

#endif
