/* synthkernel.c: sv_synth's arguments and launch (synthkernel.h). */
#include "synthkernel.h"

int sv_synth_run(sv_cl *cl, cl_kernel k, const sv_synth_args *a)
{
    static const char *const name = "sv_synth";
    return sv_cl_arg(k, 0, sizeof a->params, &a->params, name) ||
           sv_cl_arg(k, 1, sizeof a->lights, &a->lights, name) ||
           sv_cl_arg(k, 2, sizeof a->nimages, &a->nimages, name) ||
           sv_cl_arg(k, 3, sizeof a->npix, &a->npix, name) ||
           sv_cl_arg(k, 4, sizeof a->pixel_base, &a->pixel_base, name) ||
           sv_cl_arg(k, 5, sizeof a->seed, &a->seed, name) ||
           sv_cl_arg(k, 6, sizeof a->relative, &a->relative, name) ||
           sv_cl_arg(k, 7, sizeof a->shot, &a->shot, name) ||
           sv_cl_arg(k, 8, sizeof a->out, &a->out, name) ||
           sv_cl_arg(k, 9, sizeof a->at, &a->at, name) ||
           sv_cl_arg(k, 10, sizeof a->near, &a->near, name) ||
           sv_cl_arg(k, 11, sizeof a->cam, &a->cam, name) ||
           sv_cl_arg(k, 12, sizeof a->lw, &a->lw, name) ||
           sv_cl_run(cl, k, (size_t)a->npix, name) ? -1 : 0;
}
