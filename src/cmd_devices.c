/* cmd_devices.c: svbrdf devices: every OpenCL device of every platform,
 * as a table or (--json) as one JSON object for a script that picks one. */
#include "cli.h"
#include "clrt.h"
#include "msg.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_devices[] =
    "usage: svbrdf devices [--json]\n"
    "\n"
    "Lists every OpenCL device of every platform with its index (for --device),\n"
    "type, compute units, memory and OpenCL C version, then the platforms that\n"
    "show no device (a driver installed but not enabled, such as Mesa's rusticl\n"
    "without RUSTICL_ENABLE).\n"
    "\n"
    "  --json   one JSON object on stdout instead: \"devices\", an array of\n"
    "           objects with those fields, and \"idle_platforms\"\n"
    "           (docs/config.md, \"device\")\n";

/* Platforms installed without a device to show, on OUT: named, so that a
 * driver left disabled is not taken for a driver missing. */
static void idle_platforms_hint(FILE *out, const char *idle)
{
    if (!idle[0])
        return;
    fprintf(out, "platforms without a device: %s\n", idle);
    if (strstr(idle, "rusticl") && !getenv("RUSTICL_ENABLE"))
        fprintf(out, "   (Mesa's rusticl lists devices only where RUSTICL_ENABLE names its drivers: "
                     "RUSTICL_ENABLE=llvmpipe svbrdf devices)\n");
}

/* The list as one JSON object on stdout, for a script: every field the
 * table shows, memory in bytes, and the idle platforms as an array. */
static int print_json(const sv_cl_device_info *list, int n, const char *idle)
{
    cJSON *root = cJSON_CreateObject(), *devs, *none;
    char *text;
    if (!root || !(devs = cJSON_AddArrayToObject(root, "devices")) ||
        !(none = cJSON_AddArrayToObject(root, "idle_platforms"))) {
        cJSON_Delete(root);
        return sv_error("out of memory");
    }
    for (int i = 0; i < n; i++) {
        const sv_cl_device_info *d = &list[i];
        cJSON *o = cJSON_CreateObject();
        cJSON_AddItemToArray(devs, o);
        cJSON_AddNumberToObject(o, "index", d->index);
        cJSON_AddStringToObject(o, "name", d->name);
        cJSON_AddStringToObject(o, "platform", d->platform_name);
        cJSON_AddStringToObject(o, "platform_version", d->platform_version);
        cJSON_AddStringToObject(o, "type", sv_cl_type_name(d->type));
        cJSON_AddNumberToObject(o, "compute_units", d->compute_units);
        cJSON_AddNumberToObject(o, "memory_bytes", (double)d->global_mem);
        cJSON_AddNumberToObject(o, "largest_allocation_bytes", (double)d->max_alloc);
        cJSON_AddStringToObject(o, "opencl_c", d->c_version);
        cJSON_AddStringToObject(o, "driver", d->driver);
        cJSON_AddBoolToObject(o, "double", d->has_double);
    }
    for (const char *p = idle; *p;) {   /* "a, b" -> ["a", "b"] */
        size_t len = strcspn(p, ",");
        char name[256];
        snprintf(name, sizeof name, "%.*s", (int)len, p);
        cJSON_AddItemToArray(none, cJSON_CreateString(name));
        p += len;
        p += strspn(p, ", ");
    }
    if (!(text = cJSON_Print(root))) {
        cJSON_Delete(root);
        return sv_error("out of memory");
    }
    puts(text);
    free(text);
    cJSON_Delete(root);
    return 0;
}

int sv_cmd_devices(int argc, char **argv)
{
    sv_cl_device_info *list = NULL;
    int n = 0, json = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--json")) {
            json = 1;
            continue;
        }
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(usage_devices, stdout);
            return 0;
        }
        if (!strcmp(argv[i], "--version")) {
            sv_cli_version();
            return 0;
        }
        return sv_cli_refuse("devices", "unknown argument", argv[i], usage_devices);
    }
    if (sv_cl_list(&list, &n))
        return sv_cli_failed("devices");
    char idle[512];
    sv_cl_idle_platforms(idle, sizeof idle);
    /* --json with no device: an empty array, and the reason on stderr too */
    if (json && print_json(list, n, idle)) {
        free(list);
        return sv_cli_failed("devices");
    }
    if (n == 0) {
        free(list);
        fprintf(stderr, "svbrdf devices: no OpenCL device found: install an OpenCL driver "
                        "(Debian: pocl-opencl-icd) and check `clinfo -l`\n");
        if (!json)   /* the JSON names them */
            idle_platforms_hint(stderr, idle);
        return 1;
    }
    if (json) {
        free(list);
        return 0;
    }
    for (int i = 0; i < n; i++) {
        const sv_cl_device_info *d = &list[i];
        printf("%d: %s\n", d->index, d->name);
        printf("   platform: %s (%s)\n", d->platform_name, d->platform_version);
        printf("   type: %s, compute units: %u, memory: %.0f MiB (largest allocation %.0f MiB)\n",
               sv_cl_type_name(d->type), d->compute_units, d->global_mem / 1048576.0,
               d->max_alloc / 1048576.0);
        printf("   %s, driver %s, double: %s\n", d->c_version, d->driver,
               d->has_double ? "yes" : "no");
    }
    free(list);
    idle_platforms_hint(stdout, idle);
    return 0;
}

