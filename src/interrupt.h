/* interrupt.h: what a fit says when it is stopped by Ctrl-C or a kill
 * (SIGINT, SIGTERM, SIGHUP): how many bands are kept and that --resume
 * fits only the rest, where the signal alone would end it without a word.
 * The process still ends by that signal (status 128 + its number), as the
 * shell and a batch system expect; nothing is flushed or renamed on the
 * way, which the band files and the .partial names make safe
 * (src/checkpoint.h). */
#ifndef SV_INTERRUPT_H
#define SV_INTERRUPT_H

/* From now on a stopping signal writes "svbrdf fit: interrupted by SIGINT
 * after K of TOTAL bands: they are kept in KEPT; the same command with
 * --resume fits only the rest" (or, before the first band is stored,
 * "... before the first of its TOTAL bands was done") on stderr, after a
 * newline where NEWLINE_FIRST (a progress line on a terminal), before the
 * process ends. */
void sv_interrupt_arm(const char *kept, int total, int newline_first);

/* K bands are now stored (the count the message gives). */
void sv_interrupt_bands(int k);

/* The signals' default actions again (the run ended, either way). */
void sv_interrupt_disarm(void);

#endif
