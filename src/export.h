/* export.h: `svbrdf export` (docs/export.md): the maps as a glTF 2.0 asset,
 * a textured quad whose material carries them through the core
 * metallic-roughness model and KHR_materials_anisotropy, _specular and _ior. */
#ifndef SV_EXPORT_H
#define SV_EXPORT_H

typedef struct {
    const char *maps_dir;
    const char *gltf;      /* OUT.gltf; the buffer and textures go beside it */
    double size;           /* the quad's longer side, in metres */
    double scale;          /* radiance scale (docs/export.md); 0: chosen from the maps */
} sv_export_opts;

int sv_run_export(const sv_export_opts *o);

/* The glTF parameters of one pixel (docs/export.md, "Mapping"): roughness,
 * anisotropy strength and direction from alpha_x, alpha_y and phi_a. */
typedef struct {
    double roughness, strength, dir_x, dir_y;
} sv_gltf_aniso;

sv_gltf_aniso sv_gltf_anisotropy(double alpha_x, double alpha_y, double phi_a);

#endif
