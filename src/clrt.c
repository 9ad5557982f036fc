/* clrt.c: OpenCL devices, contexts, programs (with a binary cache) and checked calls. */
#include "clrt.h"
#include "hash.h"
#include "fsutil.h"
#include "msg.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

const char *sv_cl_strerror(cl_int err)
{
    switch (err) {
#define E(x) case x: return #x;
    E(CL_SUCCESS) E(CL_DEVICE_NOT_FOUND) E(CL_DEVICE_NOT_AVAILABLE) E(CL_COMPILER_NOT_AVAILABLE)
    E(CL_MEM_OBJECT_ALLOCATION_FAILURE) E(CL_OUT_OF_RESOURCES) E(CL_OUT_OF_HOST_MEMORY)
    E(CL_PROFILING_INFO_NOT_AVAILABLE) E(CL_MEM_COPY_OVERLAP) E(CL_IMAGE_FORMAT_MISMATCH)
    E(CL_IMAGE_FORMAT_NOT_SUPPORTED) E(CL_BUILD_PROGRAM_FAILURE) E(CL_MAP_FAILURE)
    E(CL_MISALIGNED_SUB_BUFFER_OFFSET) E(CL_COMPILE_PROGRAM_FAILURE) E(CL_LINKER_NOT_AVAILABLE)
    E(CL_LINK_PROGRAM_FAILURE) E(CL_INVALID_VALUE) E(CL_INVALID_DEVICE_TYPE)
    E(CL_INVALID_PLATFORM) E(CL_INVALID_DEVICE) E(CL_INVALID_CONTEXT)
    E(CL_INVALID_QUEUE_PROPERTIES) E(CL_INVALID_COMMAND_QUEUE) E(CL_INVALID_HOST_PTR)
    E(CL_INVALID_MEM_OBJECT) E(CL_INVALID_BINARY) E(CL_INVALID_BUILD_OPTIONS)
    E(CL_INVALID_PROGRAM) E(CL_INVALID_PROGRAM_EXECUTABLE) E(CL_INVALID_KERNEL_NAME)
    E(CL_INVALID_KERNEL_DEFINITION) E(CL_INVALID_KERNEL) E(CL_INVALID_ARG_INDEX)
    E(CL_INVALID_ARG_VALUE) E(CL_INVALID_ARG_SIZE) E(CL_INVALID_KERNEL_ARGS)
    E(CL_INVALID_WORK_DIMENSION) E(CL_INVALID_WORK_GROUP_SIZE) E(CL_INVALID_WORK_ITEM_SIZE)
    E(CL_INVALID_GLOBAL_OFFSET) E(CL_INVALID_EVENT_WAIT_LIST) E(CL_INVALID_EVENT)
    E(CL_INVALID_OPERATION) E(CL_INVALID_BUFFER_SIZE) E(CL_INVALID_GLOBAL_WORK_SIZE)
#undef E
    case -1001: return "CL_PLATFORM_NOT_FOUND_KHR (no OpenCL platform is installed)";
    default: return "unknown OpenCL error";
    }
}

const char *sv_cl_type_name(cl_device_type type)
{
    if (type & CL_DEVICE_TYPE_GPU)
        return "gpu";
    if (type & CL_DEVICE_TYPE_CPU)
        return "cpu";
    if (type & CL_DEVICE_TYPE_ACCELERATOR)
        return "accelerator";
    return "other";
}

int sv_cl_need_double(const sv_cl *cl, const char *setting)
{
    if (cl->info.has_double)
        return 0;
    return sv_error("%s \"double\": device '%s' (%s) has no double precision (cl_khr_fp64); "
                    "use \"single\" or another device (see `svbrdf devices`)", setting,
                    cl->info.name, cl->info.platform_name);
}

static void device_string(cl_device_id d, cl_device_info what, char *buf, size_t n)
{
    buf[0] = '\0';
    if (clGetDeviceInfo(d, what, n, buf, NULL) != CL_SUCCESS)
        snprintf(buf, n, "?");
    buf[n - 1] = '\0';
}

int sv_cl_list(sv_cl_device_info **list, int *count)
{
    cl_uint np = 0;
    cl_platform_id *plats = NULL;
    sv_cl_device_info *out = NULL;
    int n = 0;
    cl_int err = clGetPlatformIDs(0, NULL, &np);
    *list = NULL;
    *count = 0;
    if (err == -1001 || np == 0)
        return 0;
    if (err != CL_SUCCESS)
        return sv_error("clGetPlatformIDs: %s", sv_cl_strerror(err));
    if (!(plats = calloc(np, sizeof *plats)))
        return sv_error("out of memory");
    if ((err = clGetPlatformIDs(np, plats, NULL)) != CL_SUCCESS) {
        free(plats);
        return sv_error("clGetPlatformIDs: %s", sv_cl_strerror(err));
    }
    for (cl_uint p = 0; p < np; p++) {
        cl_uint nd = 0;
        cl_device_id ids[64];
        char pname[256] = "?";
        clGetPlatformInfo(plats[p], CL_PLATFORM_NAME, sizeof pname, pname, NULL);
        err = clGetDeviceIDs(plats[p], CL_DEVICE_TYPE_ALL, 64, ids, &nd);
        if (err == CL_DEVICE_NOT_FOUND || nd == 0)
            continue;
        if (err != CL_SUCCESS) {
            sv_warn("OpenCL platform '%s' skipped: clGetDeviceIDs: %s\n", pname, sv_cl_strerror(err));
            continue;
        }
        if (nd > 64)
            nd = 64;
        sv_cl_device_info *grown = realloc(out, (size_t)(n + (int)nd) * sizeof *out);
        if (!grown) {
            free(out);
            free(plats);
            return sv_error("out of memory");
        }
        out = grown;
        for (cl_uint d = 0; d < nd; d++) {
            sv_cl_device_info *info = &out[n];
            char ext[8192];
            memset(info, 0, sizeof *info);
            info->index = n;
            info->platform = plats[p];
            info->id = ids[d];
            snprintf(info->platform_name, sizeof info->platform_name, "%s", pname);
            clGetPlatformInfo(plats[p], CL_PLATFORM_VERSION, sizeof info->platform_version,
                              info->platform_version, NULL);
            clGetDeviceInfo(ids[d], CL_DEVICE_TYPE, sizeof info->type, &info->type, NULL);
            device_string(ids[d], CL_DEVICE_NAME, info->name, sizeof info->name);
            device_string(ids[d], CL_DEVICE_VENDOR, info->vendor, sizeof info->vendor);
            device_string(ids[d], CL_DEVICE_VERSION, info->version, sizeof info->version);
            device_string(ids[d], CL_DRIVER_VERSION, info->driver, sizeof info->driver);
            device_string(ids[d], CL_DEVICE_OPENCL_C_VERSION, info->c_version,
                          sizeof info->c_version);
            device_string(ids[d], CL_DEVICE_EXTENSIONS, ext, sizeof ext);
            info->has_double = strstr(ext, "cl_khr_fp64") != NULL;
            clGetDeviceInfo(ids[d], CL_DEVICE_MAX_COMPUTE_UNITS, sizeof info->compute_units,
                            &info->compute_units, NULL);
            clGetDeviceInfo(ids[d], CL_DEVICE_GLOBAL_MEM_SIZE, sizeof info->global_mem,
                            &info->global_mem, NULL);
            clGetDeviceInfo(ids[d], CL_DEVICE_MAX_MEM_ALLOC_SIZE, sizeof info->max_alloc,
                            &info->max_alloc, NULL);
            clGetDeviceInfo(ids[d], CL_DEVICE_MAX_WORK_GROUP_SIZE, sizeof info->max_work_group,
                            &info->max_work_group, NULL);
            info->float_width = 1;
            clGetDeviceInfo(ids[d], CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT, sizeof info->float_width,
                            &info->float_width, NULL);
            n++;
        }
    }
    free(plats);
    *list = out;
    *count = n;
    return 0;
}

void sv_cl_idle_platforms(char *names, size_t size)
{
    cl_platform_id plats[32];
    cl_uint np = 0;
    names[0] = '\0';
    if (clGetPlatformIDs(32, plats, &np) != CL_SUCCESS)
        return;
    for (cl_uint p = 0; p < np && p < 32; p++) {
        cl_uint nd = 0;
        char pname[128] = "?";
        if (clGetDeviceIDs(plats[p], CL_DEVICE_TYPE_ALL, 0, NULL, &nd) == CL_SUCCESS && nd > 0)
            continue;
        clGetPlatformInfo(plats[p], CL_PLATFORM_NAME, sizeof pname, pname, NULL);
        size_t used = strlen(names);
        snprintf(names + used, size - used, "%s%s", used ? ", " : "", pname);
    }
}

static int contains_nocase(const char *hay, const char *needle)
{
    size_t nl = strlen(needle);
    for (; *hay; hay++)
        if (strncasecmp(hay, needle, nl) == 0)
            return 1;
    return 0;
}

int sv_cl_select(const sv_device_sel *sel, const sv_cl_device_info *list, int count)
{
    if (count == 0)
        return sv_error("no OpenCL device found: install an OpenCL driver (Debian: pocl-opencl-icd) "
                        "and check `clinfo -l`");
    switch (sel->kind) {
    case SV_DEVSEL_INDEX:
        if (sel->index >= count)
            return sv_error("device %d does not exist: there %s %d device%s (see `svbrdf devices`)",
                            sel->index, count == 1 ? "is" : "are", count, count == 1 ? "" : "s");
        return sel->index;
    case SV_DEVSEL_TYPE:
        for (int i = 0; i < count; i++)
            if (!strcasecmp(sv_cl_type_name(list[i].type), sel->text))
                return i;
        return sv_error("no OpenCL device of type '%s' (see `svbrdf devices`)", sel->text);
    case SV_DEVSEL_NAME:
        for (int i = 0; i < count; i++)
            if (contains_nocase(list[i].name, sel->text) ||
                contains_nocase(list[i].platform_name, sel->text))
                return i;
        return sv_error("no OpenCL device or platform name contains '%s' (see `svbrdf devices`)",
                        sel->text);
    default:
        /* A GPU when there is one, else the first device. */
        for (int i = 0; i < count; i++)
            if (list[i].type & CL_DEVICE_TYPE_GPU)
                return i;
        return 0;
    }
}

sv_cl *sv_cl_open(const sv_device_sel *sel)
{
    sv_cl_device_info *list = NULL;
    int count = 0, i;
    cl_int err;
    sv_cl *cl = NULL;
    if (sv_cl_list(&list, &count))
        return NULL;
    if ((i = sv_cl_select(sel, list, count)) < 0)
        goto fail;
    if (!(cl = calloc(1, sizeof *cl))) {
        sv_error("out of memory");
        goto fail;
    }
    cl->info = list[i];
    cl->ctx = clCreateContext(NULL, 1, &cl->info.id, NULL, NULL, &err);
    if (err != CL_SUCCESS) {
        sv_error("clCreateContext on '%s': %s", cl->info.name, sv_cl_strerror(err));
        goto fail;
    }
    cl->queue = clCreateCommandQueue(cl->ctx, cl->info.id, 0, &err);
    if (err != CL_SUCCESS) {
        sv_error("clCreateCommandQueue on '%s': %s", cl->info.name, sv_cl_strerror(err));
        goto fail;
    }
    free(list);
    return cl;
fail:
    free(list);
    sv_cl_close(cl);
    return NULL;
}

void sv_cl_close(sv_cl *cl)
{
    if (!cl)
        return;
    if (cl->queue) {
        clFinish(cl->queue);
        clReleaseCommandQueue(cl->queue);
    }
    if (cl->ctx)
        clReleaseContext(cl->ctx);
    free(cl);
}

/* ---- kernel sources ------------------------------------------------------ */

const char *sv_kernel_dir(void)
{
    static char dir[PATH_MAX];
    const char *env = getenv("SVBRDF_KERNEL_DIR");
    char exe[PATH_MAX];
    ssize_t n;
    if (env && env[0])
        return env;
    n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        size_t bl = strlen(SVBRDF_BUILD_DIR);
        exe[n] = '\0';
        if (strncmp(exe, SVBRDF_BUILD_DIR, bl) == 0 && exe[bl] == '/') {
            snprintf(dir, sizeof dir, "%s", SVBRDF_SOURCE_KERNEL_DIR);
            return dir;
        }
    }
    return SVBRDF_KERNEL_DIR;
}

typedef struct {
    char *text;
    size_t len, cap;
    char seen[32][64];   /* headers already inlined (each once, like include guards) */
    int nseen;
} source_buf;

static int append(source_buf *s, const char *text, size_t n)
{
    if (s->len + n + 1 > s->cap) {
        size_t cap = (s->len + n + 1) * 2;
        char *g = realloc(s->text, cap);
        if (!g)
            return sv_error("out of memory");
        s->text = g;
        s->cap = cap;
    }
    memcpy(s->text + s->len, text, n);
    s->len += n;
    s->text[s->len] = '\0';
    return 0;
}

/* Inlines `#include "x.h"` from the kernel folder, so that the program is one
 * string: no -I path (which some compilers mishandle with spaces) and the
 * binary cache's key covers every header. System includes are left alone. */
static int expand(source_buf *s, const char *dir, const char *file, int depth)
{
    char path[PATH_MAX];
    size_t len;
    char *text, *line, *next;
    if (depth > 8)
        return sv_error("%s: includes nested too deep", file);
    snprintf(path, sizeof path, "%s/%s", dir, file);
    if (!(text = sv_read_file(path, &len)))
        return sv_error_prefix("kernel source: ");
    for (line = text; line && *line; line = next) {
        char name[64];
        next = strchr(line, '\n');
        if (next)
            next++;
        if (sscanf(line, " #include \"%63[^\"]\"", name) == 1) {
            int seen = 0;
            for (int i = 0; i < s->nseen; i++)
                seen |= !strcmp(s->seen[i], name);
            if (!seen) {
                if (s->nseen == 32) {
                    free(text);
                    return sv_error("%s: too many headers", file);
                }
                snprintf(s->seen[s->nseen++], 64, "%s", name);
                if (expand(s, dir, name, depth + 1)) {
                    free(text);
                    return -1;
                }
            }
            continue;
        }
        if (append(s, line, next ? (size_t)(next - line) : strlen(line))) {
            free(text);
            return -1;
        }
    }
    free(text);
    return 0;
}

/* ---- binary cache ------------------------------------------------------- */

static int cache_dir(char *out, size_t n)
{
    const char *env = getenv("SVBRDF_CACHE_DIR"), *xdg = getenv("XDG_CACHE_HOME"),
               *home = getenv("HOME");
    if (env && !strcmp(env, "off"))
        return -1;
    if (env && env[0])
        snprintf(out, n, "%s", env);
    else if (xdg && xdg[0])
        snprintf(out, n, "%s/svbrdf", xdg);
    else if (home && home[0])
        snprintf(out, n, "%s/.cache/svbrdf", home);
    else
        return -1;
    /* mkdir -p, quietly: a missing cache only costs build time */
    for (char *c = out + 1; *c; c++) {
        if (*c == '/') {
            *c = '\0';
            mkdir(out, 0755);
            *c = '/';
        }
    }
    mkdir(out, 0755);
    return 0;
}

static cl_program from_cache(sv_cl *cl, const char *path)
{
    size_t len;
    unsigned char *bin;
    cl_int err, status;
    cl_program prog;
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fclose(f);
    if (!(bin = (unsigned char *)sv_read_file(path, &len))) {
        sv_error_clear();
        return NULL;
    }
    prog = clCreateProgramWithBinary(cl->ctx, 1, &cl->info.id, &len,
                                     (const unsigned char **)&bin, &status, &err);
    free(bin);
    if (err != CL_SUCCESS || status != CL_SUCCESS)
        return NULL;
    if (clBuildProgram(prog, 1, &cl->info.id, "", NULL, NULL) != CL_SUCCESS) {
        clReleaseProgram(prog);
        return NULL;
    }
    return prog;
}

static void to_cache(sv_cl *cl, cl_program prog, const char *path)
{
    size_t size = 0;
    unsigned char *bin;
    char tmp[PATH_MAX + 32];
    FILE *f;
    if (clGetProgramInfo(prog, CL_PROGRAM_BINARY_SIZES, sizeof size, &size, NULL) != CL_SUCCESS ||
        size == 0 || !(bin = malloc(size)))
        return;
    (void)cl;
    if (clGetProgramInfo(prog, CL_PROGRAM_BINARIES, sizeof bin, &bin, NULL) == CL_SUCCESS) {
        /* write then rename, so a concurrent run never reads half a binary */
        snprintf(tmp, sizeof tmp, "%s.%ld.tmp", path, (long)getpid());
        if ((f = fopen(tmp, "wb"))) {
            int ok = fwrite(bin, 1, size, f) == size;
            ok &= fclose(f) == 0;
            if (!ok || rename(tmp, path) != 0)
                unlink(tmp);
        }
    }
    free(bin);
}

cl_program sv_cl_program(sv_cl *cl, const char *file, const char *options)
{
    const char *dir = sv_kernel_dir();
    source_buf src = {0};
    char opts[1024], cdir[PATH_MAX], cpath[PATH_MAX + 64];
    cl_program prog = NULL;
    cl_int err;
    int cached = 0;
    snprintf(opts, sizeof opts, "-cl-std=CL1.2 %s", options ? options : "");
    if (expand(&src, dir, file, 0)) {
        sv_error_prefix("kernel folder %s: ", dir);
        return NULL;
    }
    if (cache_dir(cdir, sizeof cdir) == 0) {
        uint64_t h = SV_FNV_SEED;
        h = sv_fnv1a(h, src.text, src.len);
        h = sv_fnv1a(h, opts, strlen(opts) + 1);
        h = sv_fnv1a(h, cl->info.name, strlen(cl->info.name) + 1);
        h = sv_fnv1a(h, cl->info.version, strlen(cl->info.version) + 1);
        h = sv_fnv1a(h, cl->info.driver, strlen(cl->info.driver) + 1);
        h = sv_fnv1a(h, cl->info.platform_version, strlen(cl->info.platform_version) + 1);
        snprintf(cpath, sizeof cpath, "%s/%016llx.clbin", cdir, (unsigned long long)h);
        cached = 1;
        if ((prog = from_cache(cl, cpath))) {
            free(src.text);
            return prog;
        }
    }
    {
        const char *text = src.text;
        prog = clCreateProgramWithSource(cl->ctx, 1, &text, &src.len, &err);
    }
    if (err != CL_SUCCESS) {
        free(src.text);
        sv_error("%s: clCreateProgramWithSource: %s", file, sv_cl_strerror(err));
        return NULL;
    }
    free(src.text);
    err = clBuildProgram(prog, 1, &cl->info.id, opts, NULL, NULL);
    if (err != CL_SUCCESS) {
        size_t loglen = 0;
        char *log = NULL;
        clGetProgramBuildInfo(prog, cl->info.id, CL_PROGRAM_BUILD_LOG, 0, NULL, &loglen);
        if (loglen && (log = malloc(loglen + 1))) {
            clGetProgramBuildInfo(prog, cl->info.id, CL_PROGRAM_BUILD_LOG, loglen, log, NULL);
            log[loglen] = '\0';
        }
        sv_error("%s/%s: build failed on '%s' (%s), options '%s'; build log:\n%s", dir, file,
                 cl->info.name, sv_cl_strerror(err), opts, log ? log : "(none)");
        free(log);
        clReleaseProgram(prog);
        return NULL;
    }
    if (cached)
        to_cache(cl, prog, cpath);
    return prog;
}

cl_kernel sv_cl_kernel(cl_program prog, const char *name)
{
    cl_int err;
    cl_kernel k = clCreateKernel(prog, name, &err);
    if (err != CL_SUCCESS) {
        sv_error("clCreateKernel %s: %s", name, sv_cl_strerror(err));
        return NULL;
    }
    return k;
}

int sv_cl_is_out_of_memory(cl_int err)
{
    return err == CL_MEM_OBJECT_ALLOCATION_FAILURE || err == CL_OUT_OF_RESOURCES ||
           err == CL_OUT_OF_HOST_MEMORY || err == CL_INVALID_BUFFER_SIZE;
}

cl_mem sv_cl_buffer(sv_cl *cl, cl_mem_flags flags, size_t size, const char *what)
{
    cl_int err;
    cl_mem m;
    if (size == 0)
        size = 4;
    m = clCreateBuffer(cl->ctx, flags, size, NULL, &err);
    if (err != CL_SUCCESS) {
        cl->last_error = err;
        sv_error("clCreateBuffer %s (%zu bytes) on '%s': %s", what, size, cl->info.name,
                 sv_cl_strerror(err));
        return NULL;
    }
    return m;
}

int sv_cl_write(sv_cl *cl, cl_mem buf, size_t size, const void *data, const char *what)
{
    cl_int err = clEnqueueWriteBuffer(cl->queue, buf, CL_TRUE, 0, size, data, 0, NULL, NULL);
    if (err != CL_SUCCESS && (cl->last_error = err))
        return sv_error("upload of %s (%zu bytes): %s", what, size, sv_cl_strerror(err));
    return 0;
}

int sv_cl_read(sv_cl *cl, cl_mem buf, size_t size, void *data, const char *what)
{
    cl_int err = clEnqueueReadBuffer(cl->queue, buf, CL_TRUE, 0, size, data, 0, NULL, NULL);
    if (err != CL_SUCCESS && (cl->last_error = err))
        return sv_error("download of %s (%zu bytes): %s", what, size, sv_cl_strerror(err));
    return 0;
}

int sv_cl_arg(cl_kernel k, cl_uint index, size_t size, const void *value, const char *kname)
{
    cl_int err = clSetKernelArg(k, index, size, value);
    if (err != CL_SUCCESS)
        return sv_error("%s: argument %u: %s", kname, index, sv_cl_strerror(err));
    return 0;
}

int sv_cl_run(sv_cl *cl, cl_kernel k, size_t n, const char *kname)
{
    /* A fixed local size: PoCL compiles one variant per local size. */
    size_t local = 64, global, kmax = 0;
    cl_int err;
    if (local > cl->info.max_work_group)
        local = cl->info.max_work_group;
    /* a kernel heavy in registers may allow less than the device does */
    if (clGetKernelWorkGroupInfo(k, cl->info.id, CL_KERNEL_WORK_GROUP_SIZE, sizeof kmax, &kmax,
                                 NULL) == CL_SUCCESS && kmax > 0)
        while (local > kmax)
            local /= 2;
    global = (n + local - 1) / local * local;
    err = clEnqueueNDRangeKernel(cl->queue, k, 1, NULL, &global, &local, 0, NULL, NULL);
    if (err == CL_SUCCESS)
        err = clFinish(cl->queue);
    if (err != CL_SUCCESS && (cl->last_error = err))
        return sv_error("%s over %zu work-items on '%s': %s", kname, n, cl->info.name,
                        sv_cl_strerror(err));
    return 0;
}
