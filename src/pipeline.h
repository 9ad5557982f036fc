/* pipeline.h: the commands' work, behind the CLI. */
#ifndef SV_PIPELINE_H
#define SV_PIPELINE_H

#include <stddef.h>

#include "config.h"

/* Renders a synthetic capture, its ground-truth maps and a fit config. */
int sv_run_synth(const sv_synth_config *cfg);
/* Fits a capture (at this stage: DFT and Fourier estimates) and writes maps. */
int sv_run_fit(const sv_fit_config *cfg);

/* "-DSV_NCH=3 -DSV_DIST=0" into buf. */
const char *sv_kernel_options(char *buf, size_t n, int channels, int distribution);

#endif
