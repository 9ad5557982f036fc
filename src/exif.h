/* exif.h: the exposure settings a photograph's EXIF block records
 * (EXIF 2.3: ExposureTime, FNumber, PhotographicSensitivity), read from a
 * JPEG's APP1 segment, a PNG's eXIf chunk or a TIFF's EXIF directory, so that a capture whose
 * camera changed its exposure between photos can be told. */
#ifndef SV_EXIF_H
#define SV_EXIF_H

typedef struct {
    double time;     /* ExposureTime, seconds; 0 where not recorded */
    double fnumber;  /* FNumber; 0 where not recorded */
    double iso;      /* PhotographicSensitivity (ISOSpeedRatings); 0 where not recorded */
} sv_exif_exposure;

/* 1 with what REF records (some fields may be 0) when it is a JPEG, PNG or
 * TIFF whose EXIF block names at least one of the three; 0 otherwise (no
 * EXIF, another format, a damaged block: nothing is said of it). REF may
 * name a page of a TIFF stack ("stack.tif[page=N]", src/pageref.h): that
 * page's own EXIF directory. */
int sv_exif_read_exposure(const char *ref, sv_exif_exposure *out);

/* The light the settings let in, relative: time x sensitivity / f-number^2,
 * over the fields both A and B record; 0 when they share none. */
double sv_exif_relative(const sv_exif_exposure *a, const sv_exif_exposure *b);

/* For a setting taken from the photos' EXIF: the errors begin with CONTEXT
 * (the setting, say 'exposure "exif"') and name each photo as NAME 'PATH'
 * (its place in the configuration, say "inputs[3]"). */

/* What PATH records, into *E: 0, or -1 after an error that says it records
 * no exposure settings and ends with HINT (what to give instead). */
int sv_exif_read_named(const char *path, const char *name, const char *context, const char *hint,
                       sv_exif_exposure *e);

/* Photo A's exposure relative to photo B's (sv_exif_relative of their
 * settings EA and EB) into *REL: 0, or -1 after an error naming both where
 * they record no setting in common. */
int sv_exif_ratio(const char *a, const char *a_name, const sv_exif_exposure *ea, const char *b, const char *b_name,
                  const sv_exif_exposure *eb, const char *context, double *rel);

/* "1/125 s, f/8, ISO 100" (the fields recorded) into BUF. */
const char *sv_exif_describe(const sv_exif_exposure *e, char *buf, int size);

#endif
