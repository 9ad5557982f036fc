/* params.h: layout of the per-pixel parameter buffers shared by the synthetic
 * renderer, the estimate kernel and the host map writers.  Buffers are
 * structure-of-arrays: parameter j of pixel p lives at [j * npix + p], so
 * neighbouring work-items read neighbouring addresses. */
#ifndef SV_PARAMS_H
#define SV_PARAMS_H

#define SV_P_KD     0   /* kd, 3 slots (a gray capture uses slot 0) */
#define SV_P_KS     3   /* ks, 3 slots */
#define SV_P_AX     6   /* alpha_x (along phi_a), >= alpha_y */
#define SV_P_AY     7   /* alpha_y */
#define SV_P_P      8   /* exppow shape exponent (1 for the other distributions) */
#define SV_P_PHIA   9   /* anisotropy axis azimuth, radians, [0, pi) */
#define SV_P_THN   10   /* shading normal elevation, radians */
#define SV_P_PHIN  11   /* shading normal azimuth, radians, [0, 2 pi) */
#define SV_P_RESID 12   /* relative RMS residual of the model at these values */
#define SV_P_SIG_PHIA 13 /* standard errors (0 where not computed): phi_a, radians */
#define SV_P_SIG_AX 14  /* alpha_x */
#define SV_P_SIG_AY 15  /* alpha_y */
#define SV_P_SIG_KS 16  /* ks, 3 slots */
#define SV_P_SIG_N  19  /* the normal's direction, radians */
#define SV_P_SIG_P  20  /* p (exppow) */
#define SV_P_SIG_RELIGHT 21 /* the rendering under other lights, relative (lm_finish.h's relight_sigma) */
#define SV_P_SIG_KD 22 /* kd, 3 slots */
#define SV_P_COUNT 25

/* Settings of the LM kernels, passed as a float array. */
#define SV_S_ALPHA_MIN   0
#define SV_S_THETA_MAX   1   /* radians */
#define SV_S_PRIOR_W     2   /* one-ring rule: strength of the roughness prior, times the
                                pixel's relative residual (0: off) */
#define SV_S_PRIOR_LA    3   /* its log mean roughness, log sqrt(alpha_x alpha_y) */
#define SV_S_TOL         4   /* relative cost decrease that ends the iterations */
#define SV_S_MAX_ITER    5
#define SV_S_RETRY       6   /* relative RMS residual above which more starts are tried */
#define SV_S_STAGED_TOL  7   /* relative decrease of an accepted step that ends a spectral or
                                diffuse run (they only start the full fit) */
#define SV_S_LOG_ALPHA_MIN 8 /* log alpha_min and tan theta_max, the bounds as the fit */
#define SV_S_TAN_THETA_MAX 9 /* keeps them (computed once, not every step) */
#define SV_S_STEP_BUDGET 10  /* steps of the LM kernels' loop a launch runs (0: all), on
                              * devices that end loops after a number of iterations */
#define SV_S_LOG_KS_MAX  11  /* log of fit.ks_max, the upper bound of ks */
#define SV_S_RETRY_CORR  12  /* fit.retry_correlation: a residual more structured than this
                                (residual_structure in lm_costs.h) also gets more starts; 1: off */
#define SV_S_ONE_RING    13  /* 1: one ring, or several at one elevation (sv_one_ring): the
                                ridge the one-ring rule and its starts are for */
#define SV_S_NEAR_D      14  /* light_distance in pixels (the lights' distance from the
                                rig's axis); 0: distant lights (model.h sv_near_dir) */
#define SV_S_CENTRE_X    15  /* where that axis meets the sample (light_centre; by default */
#define SV_S_CENTRE_Y    16  /* the images' centre), pixels, x right and y down */
#define SV_S_CAM_D       17  /* camera_distance in pixels (the camera's height over the */
#define SV_S_CAM_X       18  /* images' centre); 0: the distant view +z. CAM_X, CAM_Y: that */
#define SV_S_CAM_Y       19  /* centre from the rig's axis, +y up (model.h sv_near_view) */
#define SV_S_COUNT       20

/* A channel's ks within this much of log fit.ks_max (0.1%) is at the
 * bound: flagged at_bound by the LM kernel, counted by the fit's summary. */
#define SV_KS_AT_MAX_LOG 1e-3f

/* sv_lm_full's option bits: the doubtful pixels' extra starts (the first
 * loop); a later loop (its estimate argument then holds the previous
 * loop's fit); the last loop. */
#define SV_FULL_MORE_STARTS 1
#define SV_FULL_LATER_LOOP  2
#define SV_FULL_LAST_LOOP   4   /* the loop whose maps are kept: sigma_relight */

/* Distributions (MODEL.md): the kernels get one as -DSV_DIST=... */
#define SV_DIST_GGX      0
#define SV_DIST_BECKMANN 1
#define SV_DIST_EXPPOW   2

/* Largest ring the kernels are built for (the size of their per-ring
 * private arrays): 64, or the capture's largest ring where that is larger
 * (fitdev.c passes -DSV_MAX_RING_N), so that common captures keep small
 * arrays and their cached programs. */
#ifndef SV_MAX_RING_N
#define SV_MAX_RING_N   64
#endif
#define SV_MAX_HARMONIC (SV_MAX_RING_N / 2)

#endif
