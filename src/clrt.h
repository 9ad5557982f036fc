/* clrt.h: the OpenCL runtime: device discovery and selection, one context and
 * queue per device in use, programs built from kernels/ (with their headers
 * inlined, so the build is the same on every implementation), a cache of
 * compiled binaries, and checked calls whose errors are named. */
#ifndef SV_CLRT_H
#define SV_CLRT_H

#include <CL/cl.h>
#include <stddef.h>

#include "config.h"

typedef struct {
    int index;                   /* position in `svbrdf devices` */
    cl_platform_id platform;
    cl_device_id id;
    cl_device_type type;
    char name[256], vendor[256], version[256], driver[256], c_version[256];
    char platform_name[256], platform_version[256];
    cl_uint compute_units;
    cl_ulong global_mem, max_alloc;
    size_t max_work_group;
    cl_uint float_width;         /* CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT */
    int has_double;
} sv_cl_device_info;

typedef struct {
    sv_cl_device_info info;
    cl_context ctx;
    cl_command_queue queue;
    cl_int last_error;           /* of the last failed buffer, transfer or run call */
} sv_cl;

/* The error says the device (or the host for it) ran out of memory. */
int sv_cl_is_out_of_memory(cl_int err);

const char *sv_cl_strerror(cl_int err);
const char *sv_cl_type_name(cl_device_type type);
/* 0 if the device has double precision (cl_khr_fp64); else -1, with a
 * message naming the setting that asked for it and the device. */
int sv_cl_need_double(const sv_cl *cl, const char *setting);

/* Every device of every platform; a platform that fails is skipped with a
 * warning.  *list is malloc'ed. Returns 0 with *count = 0 when there is none. */
int sv_cl_list(sv_cl_device_info **list, int *count);
/* The names of the platforms that list no device, ", " between them, in
 * NAMES (empty when there is none): a driver installed but not enabled,
 * such as Mesa's rusticl without RUSTICL_ENABLE, shows this way. */
void sv_cl_idle_platforms(char *names, size_t size);
/* Index into list of the device that sel picks, or -1 with a message. */
int sv_cl_select(const sv_device_sel *sel, const sv_cl_device_info *list, int count);

/* Opens the device that sel picks (context and in-order queue). */
sv_cl *sv_cl_open(const sv_device_sel *sel);
void sv_cl_close(sv_cl *cl);

/* Builds kernels/<file> with the given options (for example "-DSV_NCH=3"),
 * from the binary cache when it holds this exact source, options, device and
 * driver.  On a build failure the message holds the build log. */
cl_program sv_cl_program(sv_cl *cl, const char *file, const char *options);
cl_kernel sv_cl_kernel(cl_program prog, const char *name);

cl_mem sv_cl_buffer(sv_cl *cl, cl_mem_flags flags, size_t size, const char *what);
int sv_cl_write(sv_cl *cl, cl_mem buf, size_t size, const void *data, const char *what);
int sv_cl_read(sv_cl *cl, cl_mem buf, size_t size, void *data, const char *what);
int sv_cl_arg(cl_kernel k, cl_uint index, size_t size, const void *value, const char *kname);
/* Runs a 1-D kernel over n work-items (rounded up; kernels bounds-check). */
int sv_cl_run(sv_cl *cl, cl_kernel k, size_t n, const char *kname);

#define SV_CL_RELEASE_MEM(m) do { if (m) clReleaseMemObject(m); (m) = NULL; } while (0)
#define SV_CL_RELEASE_KERNEL(k) do { if (k) clReleaseKernel(k); (k) = NULL; } while (0)
#define SV_CL_RELEASE_PROGRAM(p) do { if (p) clReleaseProgram(p); (p) = NULL; } while (0)

/* Folder the kernels are read from: $SVBRDF_KERNEL_DIR, else the source
 * tree for a binary that runs from the build tree, else $(pkgdatadir)/kernels. */
const char *sv_kernel_dir(void);

#endif
