/* config.h: the JSON run configurations of `svbrdf fit` and `svbrdf synth`,
 * as typed structs.  Parsing is strict (docs/config.md): an unknown key, a
 * wrong type or an out-of-range value stops the run before any work with a
 * message naming its JSON path.  Angles are degrees in JSON, radians here.
 * Relative paths in a config are relative to the config file's folder. */
#ifndef SV_CONFIG_H
#define SV_CONFIG_H

#include <stdint.h>

#define SV_MAX_RINGS 8
#define SV_MAX_DEVICES 8
/* a ring's second harmonic, whose phase gives the anisotropy axis, is
 * below the Nyquist term only from 5 images on (at 4 it is real) */
#define SV_MIN_RING_N 5
#define SV_CARD_ALBEDO 0.8     /* synth's flat_field card */
#define SV_FLAT_MAX_DEGREE 4   /* flat_field.degree: 15 terms */
#define SV_MAX_RING_IMAGES 256   /* a ring's most (a light every 1.4 degrees) */
#define SV_MAX_BRACKETS 4        /* shorter exposures of every photograph (brackets) */
#define SV_MAX_IMAGES 512        /* a capture's most, all rings together (each stays open) */
#define SV_MIN_RING_SHOTS 5      /* photographs a ring keeps where shots are missing (rings[].n's least) */
#define SV_OUTLIERS_MIN 3        /* fit.outliers' least (nonzero): below it noise is an outlier */

enum { SV_TRANSFER_LINEAR = 0, SV_TRANSFER_SRGB = 1 };
enum { SV_FORMAT_EXR = 1, SV_FORMAT_PNG = 2 };
enum { SV_DEVSEL_DEFAULT = 0, SV_DEVSEL_INDEX, SV_DEVSEL_NAME, SV_DEVSEL_TYPE };
enum { SV_SCENE_UNIFORM = 0, SV_SCENE_STRIPES, SV_SCENE_DISC, SV_SCENE_TILTED,
       SV_SCENE_POPULATION, SV_SCENE_EXTREMES, SV_SCENE_TEXTURE };

/* A shorter exposure of every photograph (docs/inputs.md, "Exposure brackets"). */
typedef struct {
    char **inputs;               /* resolved paths, one per input (NULL: none for that light) */
    int n;
    double exposure;             /* relative to the inputs' own, in (0, 1); SV_BRACKET_EXIF:
                                  * each image's from its EXIF over its input's */
} sv_bracket;
#define SV_BRACKET_EXIF -1.0

typedef struct {
    double theta_i;   /* light elevation from the normal, radians */
    double phi0;      /* azimuth of the ring's first image, radians */
    int n;            /* images in the ring */
    int sense;        /* +1: azimuth grows with the image index; -1: it decreases */
    int measured;     /* 1: each image's azimuth given ("azimuths"), phi0 and sense unused */
    double azimuth[SV_MAX_RING_IMAGES];   /* then: image j's, radians */
    int elevated;     /* 1: each image's elevation given ("elevations"); theta_i their mean where left out */
    double elevation[SV_MAX_RING_IMAGES]; /* then: image j's, radians */
} sv_ring;

typedef struct {
    int kind;         /* SV_DEVSEL_* */
    int index;        /* SV_DEVSEL_INDEX */
    char text[128];   /* name substring, or type name ("cpu", "gpu", "accelerator") */
} sv_device_sel;

typedef struct {
    int x, y, width, height;   /* width == 0: the whole image */
} sv_roi;

enum { SV_CALIB_NONE = 0, SV_CALIB_WHITE, SV_CALIB_IRRADIANCE };
enum { SV_MOTION_TRANSLATION = 0, SV_MOTION_EUCLIDEAN, SV_MOTION_AFFINE, SV_MOTION_HOMOGRAPHY };
extern const char *const sv_motion_names[];

typedef struct {
    int enabled;
    int model;                 /* SV_MOTION_* */
    int reference;             /* the image the others are registered to */
    int max_side;              /* the reduced copies ECC runs on: at most this many pixels a side */
    int iterations;
    double epsilon;
    int skip_failures;         /* on_failure "skip": an image that fails is used unaligned */
    double min_correlation;    /* below it a converged ECC still counts as a failure */
    double max_motion;         /* beyond it (an image corner's shift, over the diagonal) too */
} sv_align_settings;

typedef struct {
    char *folder;     /* resolved */
    int formats;      /* SV_FORMAT_* bits */
    int report;       /* fit: write report.html and viewer.html beside the maps */
} sv_output;

/* fit.one_ring_rule.recentre (docs/fit.md, "A centre from the capture") */
enum { SV_RECENTRE_NEVER, SV_RECENTRE_ROUGHER, SV_RECENTRE_BOTH };
extern const char *const sv_recentre_names[];   /* "never", "rougher", "both" */

/* The Levenberg-Marquardt stages (docs/fit.md). */
typedef struct {
    int estimate_only;         /* stop after the Fourier estimates */
    int loops;                 /* feedback loops of spectral, diffuse and full fits */
    int max_iterations;        /* per LM run */
    double tolerance;          /* relative cost decrease that ends an LM run */
    double staged_tolerance;   /* relative decrease of an accepted step that ends a spectral or
                                  diffuse run (they only start the full fit) */
    int second_start;          /* more starts for the full fit (phi_a + 90 deg, the estimate) */
    double retry_residual;     /* relative RMS residual above which tilted starts are tried */
    double retry_correlation;  /* residual structure (lm_costs.h residual_structure) above which they
                                  are tried too; 1: off */
    double ks_max;             /* largest ks the fit may reach, in image units (docs/fit.md) */
    double prior_weight;       /* one-ring rule: weight of the roughness prior, 0 = off */
    double prior_alpha;        /* its mean roughness sqrt(alpha_x alpha_y) */
    int recentre;              /* SV_RECENTRE_*: where the pixels the capture determines centre
                                  far from prior_alpha, which way a second pass may move it */
    double recentred_from;     /* > 0: this is that second pass, and its first was centred here */
    int lanes;                 /* pixels per work-item of the LM kernels; 0: from the device */
    int double_precision;      /* fit.precision "double": the fit's kernels in double, at most 4
                                  pixels per work-item, on devices with cl_khr_fp64 (docs/fit.md) */
    int step_budget;           /* steps of the LM kernels a launch runs; 0: all, or what the
                                  device's loop limit allows (docs/fit.md, "Loop limits") */
    double outliers;           /* samples more than this many robust standard deviations off
                                  the fit are masked and the pixel fitted again; 0: off
                                  (docs/fit.md, "Outliers") */
} sv_fit_settings;

typedef struct {
    char *file, *dir;          /* the config file and its folder */
    char **sets;               /* the --set PATH=VALUE applied to it, nsets of them (copies) */
    int nsets;
    char *mask;                      /* mask image (resolved path) or NULL: 0 = background */
    sv_align_settings align;
    struct {
        int mode;                    /* SV_CALIB_* */
        sv_roi white;                /* SV_CALIB_WHITE: the patch, in source image pixels */
        double albedo;               /* its known diffuse albedo */
        int per_image;               /* each image's light measured on the patch, divided out */
        double irradiance[3];        /* SV_CALIB_IRRADIANCE: given per channel */
    } calibration;
    struct {
        int n;                       /* images of a white card, one per input; 0: none */
        char **inputs;               /* resolved paths */
        int degree;                  /* of each image's polynomial field */
        sv_roi region;               /* where the card lies in its images; width 0: all of them */
    } flat_field;
    int nbrackets;                   /* exposure brackets (docs/inputs.md, "Exposure brackets") */
    sv_bracket brackets[SV_MAX_BRACKETS];   /* in the configuration's order */
    double light_distance;           /* the lights' distance from the rig's axis (light_centre), in
                                      * image widths (docs/model.md, "A near light"); 0: distant */
    double light_centre[2];          /* where that axis meets the sample, pixels (x right, y down);
                                      * NaN: the images' centre (nearlight.h sv_near_centre) */
    double camera_distance;          /* the camera's height over the images' centre, in image
                                      * widths (docs/model.md, "A near camera"); 0: distant */
    double device_memory_limit_mb;   /* 0: the device's own; else buffers above it fail */
    int ninputs;
    const char *inputs_key;    /* what messages call them: NULL, "inputs"; a card's capture
                                * (src/flatfield.c) "flat_field.inputs" */
    char **inputs;             /* resolved paths, ring by ring ("FILE[page=N]"
                                * for a stack's pages, src/pageref.h); NULL:
                                * a missing shot (docs/inputs.md) */
    int nmissing;              /* how many are NULL */
    int stack;                 /* inputs given as {"stack": FILE}: 1, and 2
                                * where "count" or "first" chose the pages */
    int nrings;
    sv_ring rings[SV_MAX_RINGS];
    double *exposure;          /* per image, linear values are divided by it; NULL: all 1 */
    int exposure_exif;         /* exposure "exif": from each photo's EXIF settings */
    int transfer;              /* SV_TRANSFER_* */
    int black_level;           /* code value */
    int saturation_level;      /* code value; -1: the largest code of the bit depth */
    double saturation_value;   /* float images: values at or above it are masked; 0: none */
    sv_roi roi;
    int distribution;          /* SV_DIST_* (kernels/params.h) */
    double alpha_min;          /* lower bound of alpha_y */
    double theta_max;          /* bound of the shading normal's elevation, radians */
    sv_device_sel device;      /* = devices[0] */
    sv_device_sel devices[SV_MAX_DEVICES];   /* several: they share each band's tiles */
    int ndevices;
    int tile_rows;             /* rows per band; 0: as many as memory_limit_mb allows */
    double memory_limit_mb;    /* bound of the run's resident memory, MiB */
    int resume;                /* finish an interrupted run from its stored bands */
    int dry_run;               /* check and plan the run, fit and write nothing */
    int unresumable;           /* run by a command without --resume (compare): no hint of it when stopped */
    sv_output output;
    sv_fit_settings fit;
} sv_fit_config;

typedef struct {
    double alpha_y[2];         /* population: range of alpha_y */
    double anisotropy[2];      /* range of alpha_x / alpha_y */
    double tilt_max;           /* radians; 0: flat normals */
    double peak_ratio[2];      /* specular peak / diffuse level */
} sv_population;

typedef struct {
    char *file, *dir;
    int scene;                 /* SV_SCENE_* */
    int calibrated;            /* irradiance or white_patch given: truth maps absolute */
    double misalign_shift;     /* misalign: largest shift, pixels (0: aligned) */
    double misalign_angle;     /* and rotation, degrees, of images 1..N-1 */
    double irradiance[3];      /* the light's, per channel: the images are multiplied by it */
    double *light_scale;       /* per image, its light's strength on top (a flash that varies); NULL: 1 */
    double light_distance;     /* lights that near, in image widths (inverse square); 0: distant */
    double light_centre[2];    /* from this point, pixels (x right, y down); NaN: the images' centre */
    double axis[2];            /* that point resolved (light_centre, or the images' centre) */
    double camera_distance;    /* the camera that high over the images' centre, image widths; 0: distant */
    int flat_field;            /* also write a white card's image under each light */
    int nbrackets;             /* also write each image at these shorter exposures */
    double bracket_exposure[SV_MAX_BRACKETS];
    sv_roi white_patch;        /* width 0: none; else flat, diffuse, kd = white_albedo */
    double white_albedo;
    int width, height, channels, bit_depth;
    int double_precision;      /* "precision": "double": rendered in double (cl_khr_fp64) */
    int nrings;
    sv_ring rings[SV_MAX_RINGS];
    int distribution;
    double exppow_p;           /* p of the exppow scenes */
    double noise_relative, noise_shot;
    uint32_t seed;
    int transfer, black_level;
    sv_population population;
    sv_device_sel device;
    int tile_rows;
    sv_output output;          /* the capture goes here; truth maps under truth/ */
    int dry_run;               /* --dry-run: check the folder, device and kernels, write nothing */
    char *prefix;              /* image file names: <prefix>_<k>.png */
} sv_synth_config;

enum { SV_MAX_SETS = 64 };

/* Command-line overrides, applied after parsing and before validation of
 * what they affect.  NULL / 0 fields leave the config's value. */
typedef struct {
    const char *device;
    const char *out;
    int tile_rows;
    int estimate_only;    /* fit: stop after the Fourier estimates */
    int resume;           /* fit: finish an interrupted run (docs/fit.md) */
    int dry_run;          /* fit, synth: check and plan, fit or render and write nothing */
    int json;             /* inspect: one JSON object on stdout, not the table */
    const char *sets[SV_MAX_SETS];   /* --set PATH=VALUE, in order (src/cfgset.h) */
    int nsets;
} sv_overrides;

int sv_fit_config_load(const char *file, const sv_overrides *ov, sv_fit_config *cfg);
/* The same with the N --set PATH=VALUE of SETS as the only overrides
 * (render, report and rig read a capture's configuration so). */
int sv_fit_config_load_sets(const char *file, const char *const *sets, int n, sv_fit_config *cfg);
void sv_fit_config_free(sv_fit_config *cfg);
/* The index of the first input that is a photograph (not a missing shot):
 * the one the others are compared with. */
int sv_first_input(const sv_fit_config *cfg);
/* Whether every light of the rings stands within 1 degree of one elevation:
 * what leaves ks and the roughnesses on a ridge (MODEL.md, "What one ring
 * can and cannot tell"), one ring or several. */
int sv_one_elevation(const sv_ring *rings, int nrings);
/* Whether the one-ring rule and its starts serve these rings: one ring, or
 * several at one elevation (docs/model.md). */
int sv_one_ring(const sv_ring *rings, int nrings);
/* How many inputs are photographs: the inputs less the missing shots. */
int sv_photographs(const sv_fit_config *cfg);
int sv_synth_config_load(const char *file, const sv_overrides *ov, sv_synth_config *cfg);
void sv_synth_config_free(sv_synth_config *cfg);

/* Parses a device selection as given on the command line or in JSON:
 * an index ("0"), a type ("cpu", "gpu", "accelerator", "default") or a name
 * substring. */
int sv_device_sel_parse(const char *text, sv_device_sel *sel);

extern const char *const sv_distribution_names[];   /* "ggx", "beckmann", "exppow" */
extern const char *const sv_scene_names[];
extern const char *const sv_transfer_names[];

#endif
