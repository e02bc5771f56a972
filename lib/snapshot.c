/* snapshot.c -- snapshots in memory and in HDF5 files, and XDMF sidecars.
 * Layout and guarantees: see khsph.h, "snapshots". */
#include "internal.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef KHSPH_HAVE_HDF5
#include <hdf5.h>
#endif

struct khsph_snapshot {
    size_t n;
    double t, tstar;
    int64_t step;
    double *field[KHSPH_FIELD_COUNT_]; /* NULL when absent */
    double param[KHSPH_P_COUNT_];
    unsigned char has_param[KHSPH_P_COUNT_];
};

#define SNAP_FORMAT "khsph-snapshot"
#define SNAP_VERSION 1
#define SEAL_SIZE 512 /* HDF5 user block: a power of two >= 512 */
#define SEAL_MAGIC "khsph-seal v1\n"

static int say(char *err, size_t len, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int say(char *err, size_t len, int code, const char *fmt, ...)
{
    if (err && len) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, len, fmt, ap);
        va_end(ap);
    }
    return code;
}

KHSPH_API int khsph_snapshot_new(size_t n, khsph_snapshot **out)
{
    if (!out)
        return KHSPH_ERR_NULL_ARG;
    *out = NULL;
    if (n == 0 || n > (size_t)INT32_MAX)
        return KHSPH_ERR_RANGE;
    khsph_snapshot *s = calloc(1, sizeof *s);
    if (!s)
        return KHSPH_ERR_NOMEM;
    s->n = n;
    *out = s;
    return KHSPH_OK;
}

KHSPH_API void khsph_snapshot_free(khsph_snapshot *s)
{
    if (!s)
        return;
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++)
        free(s->field[f]);
    free(s);
}

KHSPH_API int khsph_snapshot_from_system(const khsph_system *sys, khsph_snapshot **out)
{
    if (!sys || !out)
        return KHSPH_ERR_NULL_ARG;
    *out = NULL;
    if (!sys->have_particles)
        return khsph__fail(sys, KHSPH_ERR_STAGE, "no particles yet: nothing to snapshot");
    khsph_snapshot *s;
    int rc = khsph_snapshot_new(sys->n, &s);
    if (rc)
        return khsph__fail(sys, rc, "cannot allocate a snapshot of %zu particles", sys->n);
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++) {
        if (f == KHSPH_FIELD_DYE && sys->param[KHSPH_P_DYE] == 0.0)
            continue; /* no dye: the field is absent */
        s->field[f] = malloc(sys->n * sizeof(double));
        if (!s->field[f]) {
            khsph_snapshot_free(s);
            return khsph__fail(sys, KHSPH_ERR_NOMEM, "out of memory for a snapshot");
        }
        khsph_copy_field(sys, (khsph_field)f, s->field[f], sys->n);
    }
    s->t = sys->t;
    khsph_tstar(sys, &s->tstar);
    s->step = sys->steps;
    for (int p = 0; p < KHSPH_P_COUNT_; p++) {
        s->param[p] = sys->param[p];
        s->has_param[p] = 1;
    }
    *out = s;
    return KHSPH_OK;
}

KHSPH_API int khsph_snapshot_count(const khsph_snapshot *s, size_t *n)
{
    if (!s || !n)
        return KHSPH_ERR_NULL_ARG;
    *n = s->n;
    return KHSPH_OK;
}

KHSPH_API int khsph_snapshot_get_time(const khsph_snapshot *s, double *t, double *tstar,
                                      int64_t *step)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    if (t)
        *t = s->t;
    if (tstar)
        *tstar = s->tstar;
    if (step)
        *step = s->step;
    return KHSPH_OK;
}

KHSPH_API int khsph_snapshot_set_time(khsph_snapshot *s, double t, double tstar, int64_t step)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    if (!isfinite(t) || !isfinite(tstar) || step < 0)
        return KHSPH_ERR_RANGE;
    s->t = t;
    s->tstar = tstar;
    s->step = step;
    return KHSPH_OK;
}

KHSPH_API int khsph_snapshot_field(const khsph_snapshot *s, khsph_field f, const double **data)
{
    if (!s || !data)
        return KHSPH_ERR_NULL_ARG;
    *data = NULL;
    if ((int)f < 0 || f >= KHSPH_FIELD_COUNT_)
        return KHSPH_ERR_PARAM;
    if (!s->field[f])
        return KHSPH_ERR_NODATA;
    *data = s->field[f];
    return KHSPH_OK;
}

/* Values a field may hold; returns the first bad index or n. */
static size_t first_bad(khsph_field f, const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(v[i]))
            return i;
        if (f == KHSPH_FIELD_PHASE && v[i] != 1.0 && v[i] != 2.0)
            return i;
        if (f == KHSPH_FIELD_ID && (v[i] != floor(v[i]) || fabs(v[i]) > INT32_MAX))
            return i;
    }
    return n;
}

KHSPH_API int khsph_snapshot_set_field(khsph_snapshot *s, khsph_field f, const double *data)
{
    if (!s || !data)
        return KHSPH_ERR_NULL_ARG;
    if ((int)f < 0 || f >= KHSPH_FIELD_COUNT_)
        return KHSPH_ERR_PARAM;
    if (first_bad(f, data, s->n) != s->n)
        return KHSPH_ERR_RANGE;
    if (!s->field[f] && !(s->field[f] = malloc(s->n * sizeof(double))))
        return KHSPH_ERR_NOMEM;
    memcpy(s->field[f], data, s->n * sizeof(double));
    return KHSPH_OK;
}

KHSPH_API int khsph_snapshot_param(const khsph_snapshot *s, khsph_param p, double *value)
{
    if (!s || !value)
        return KHSPH_ERR_NULL_ARG;
    if (!khsph__param_valid(p))
        return KHSPH_ERR_PARAM;
    if (!s->has_param[p])
        return KHSPH_ERR_NODATA;
    *value = s->param[p];
    return KHSPH_OK;
}

KHSPH_API int khsph_snapshot_set_param(khsph_snapshot *s, khsph_param p, double value)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    if (!khsph__param_valid(p))
        return KHSPH_ERR_PARAM;
    if (isnan(value))
        return KHSPH_ERR_RANGE;
    s->param[p] = value;
    s->has_param[p] = 1;
    return KHSPH_OK;
}

static double param_or(const khsph_snapshot *s, khsph_param p, double def)
{
    return s->has_param[p] ? s->param[p] : def;
}

/* The volumes of a snapshot: mass/density when both are present (a new
 * array), else NULL, every particle L H / n; NOMEM when out of memory. */
static int snapshot_volumes(const khsph_snapshot *s, double **vol)
{
    const double *m = s->field[KHSPH_FIELD_MASS], *rho = s->field[KHSPH_FIELD_DENSITY];
    *vol = NULL;
    if (!m || !rho)
        return KHSPH_OK;
    if (!(*vol = malloc(s->n * sizeof **vol)))
        return KHSPH_ERR_NOMEM;
    for (size_t i = 0; i < s->n; i++)
        (*vol)[i] = m[i] / rho[i];
    return KHSPH_OK;
}

/* The mixing thickness's bands: dx = L / nx when nx is recorded, else 0 (the
 * measure's default). */
static double snapshot_band(const khsph_snapshot *s, double L)
{
    return s->has_param[KHSPH_P_NX] && s->param[KHSPH_P_NX] > 0.0 ? L / s->param[KHSPH_P_NX]
                                                                   : 0.0;
}

/* The phases as int32 and the volumes (snapshot_volumes) of a snapshot;
 * NOMEM or NODATA. */
static int phases_volumes(const khsph_snapshot *s, int32_t **phase, double **vol)
{
    const double *ph = s->field[KHSPH_FIELD_PHASE];
    *phase = NULL;
    *vol = NULL;
    if (!s->field[KHSPH_FIELD_X] || !ph)
        return KHSPH_ERR_NODATA;
    *phase = malloc(s->n * sizeof **phase);
    if (!*phase || snapshot_volumes(s, vol) != KHSPH_OK) {
        free(*phase);
        *phase = NULL;
        return KHSPH_ERR_NOMEM;
    }
    for (size_t i = 0; i < s->n; i++)
        (*phase)[i] = (int32_t)ph[i];
    return KHSPH_OK;
}

/* The amplitudes, the roughness and the mixing thickness of a snapshot, each
 * when asked for. */
static int interface_of(const khsph_snapshot *s, double *zeta, double *halfheight,
                        double *roughness, double *mixing)
{
    int32_t *phase;
    double *vol;
    int rc = phases_volumes(s, &phase, &vol);
    if (rc)
        return rc;
    const double L = param_or(s, KHSPH_P_LENGTH, 1.0), H = param_or(s, KHSPH_P_HEIGHT, 1.0);
    const double vdef = L * H / (double)s->n;
    if (zeta || halfheight) {
        double w = s->has_param[KHSPH_P_NX] ? 2.0 * L / s->param[KHSPH_P_NX] : 0.0;
        rc = khsph_amplitude_of(s->n, s->field[KHSPH_FIELD_X], phase, vol, L, H, w, zeta,
                                halfheight);
    }
    if (rc == KHSPH_OK && roughness) {
        const int nx = s->has_param[KHSPH_P_NX] ? (int)s->param[KHSPH_P_NX]
                                                : (int)lround(L / sqrt(vdef));
        if (!vol && (vol = malloc(s->n * sizeof *vol)) != NULL)
            for (size_t i = 0; i < s->n; i++)
                vol[i] = vdef;
        int nomem = !vol;
        if (vol)
            *roughness = khsph__roughness_of(
                s->n, s->field[KHSPH_FIELD_X], s->field[KHSPH_FIELD_Y], phase, vol, L, H,
                nx > 1 ? nx : 1, param_or(s, KHSPH_P_ROUGHNESS_BAND, 0.0), &nomem);
        rc = nomem ? KHSPH_ERR_NOMEM : KHSPH_OK;
    }
    if (rc == KHSPH_OK && mixing)
        rc = !s->field[KHSPH_FIELD_Y]
                 ? KHSPH_ERR_NODATA
                 : khsph_mixing_thickness_of(s->n, s->field[KHSPH_FIELD_Y], phase, vol, L, H,
                                             snapshot_band(s, L), mixing);
    free(phase);
    free(vol);
    return rc;
}

KHSPH_API int khsph_snapshot_amplitude(const khsph_snapshot *s, double *zeta, double *halfheight)
{
    return s ? interface_of(s, zeta, halfheight, NULL, NULL) : KHSPH_ERR_NULL_ARG;
}

KHSPH_API int khsph_snapshot_roughness(const khsph_snapshot *s, double *roughness)
{
    return s && roughness ? interface_of(s, NULL, NULL, roughness, NULL) : KHSPH_ERR_NULL_ARG;
}

KHSPH_API int khsph_snapshot_mixing_thickness(const khsph_snapshot *s, double *thickness)
{
    return s && thickness ? interface_of(s, NULL, NULL, NULL, thickness) : KHSPH_ERR_NULL_ARG;
}

KHSPH_API int khsph_snapshot_dye_measures(const khsph_snapshot *s, double *zeta,
                                          double *thickness)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    const double *dye = s->field[KHSPH_FIELD_DYE];
    const double *x = s->field[KHSPH_FIELD_X], *y = s->field[KHSPH_FIELD_Y];
    if (!dye || !x || !y)
        return KHSPH_ERR_NODATA;
    double *vol;
    int rc = snapshot_volumes(s, &vol);
    if (rc)
        return rc;
    const double L = param_or(s, KHSPH_P_LENGTH, 1.0), H = param_or(s, KHSPH_P_HEIGHT, 1.0);
    if (zeta)
        rc = khsph_dye_amplitude_of(s->n, x, dye, vol, L, H, zeta);
    if (rc == KHSPH_OK && thickness)
        rc = khsph_dye_mixing_thickness_of(s->n, y, dye, vol, L, H, snapshot_band(s, L),
                                           thickness);
    free(vol);
    return rc;
}

/* ---- atomic files ---- */

/* A temporary name beside path, unique to this process and call. */
static int temp_name(const char *path, char *buf, size_t len, unsigned salt)
{
    int k = snprintf(buf, len, "%s.tmp.%ld.%u", path, (long)getpid(), salt);
    return k > 0 && (size_t)k < len ? KHSPH_OK : KHSPH_ERR_ARG;
}

/* Write head then data to a new file tmp (removed again on failure). */
static int write_image(const char *tmp, const void *head, size_t hlen, const void *data,
                       size_t len, char *err, size_t errlen)
{
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0)
        return say(err, errlen, KHSPH_ERR_IO,
                   "cannot create '%s': %s (missing folder, read-only or full disk?)", tmp,
                   strerror(errno));
    const char *part[2] = {head, data};
    size_t left[2] = {hlen, len};
    for (int k = 0; k < 2; k++) {
        const char *p = part[k];
        while (left[k] > 0) {
            ssize_t w = write(fd, p, left[k]);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0) {
                int e = w < 0 ? errno : ENOSPC;
                close(fd);
                unlink(tmp);
                return say(err, errlen, KHSPH_ERR_IO, "cannot write '%s': %s", tmp,
                           strerror(e));
            }
            p += w;
            left[k] -= (size_t)w;
        }
    }
    if (close(fd) != 0) {
        int e = errno;
        unlink(tmp);
        return say(err, errlen, KHSPH_ERR_IO, "cannot write '%s': %s", tmp, strerror(e));
    }
    return KHSPH_OK;
}

/* fsync the file, rename it over path, fsync the folder. */
static int commit_file(const char *tmp, const char *path, char *err, size_t errlen)
{
    int fd = open(tmp, O_RDONLY);
    if (fd < 0 || fsync(fd) != 0) {
        int e = errno;
        if (fd >= 0)
            close(fd);
        unlink(tmp);
        return say(err, errlen, KHSPH_ERR_IO, "cannot sync '%s': %s", tmp, strerror(e));
    }
    close(fd);
    if (rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        return say(err, errlen, KHSPH_ERR_IO, "cannot rename '%s' to '%s': %s", tmp, path,
                   strerror(e));
    }
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *(slash == dir ? slash + 1 : slash) = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    int dfd = open(dir, O_RDONLY);
    if (dfd >= 0) {
        fsync(dfd); /* best effort: some file systems refuse directory sync */
        close(dfd);
    }
    return KHSPH_OK;
}

KHSPH_API int khsph_xdmf_write_fields(const char *path, size_t nsnap, const char *const *h5,
                                      const double *times, const size_t *counts,
                                      const khsph_field *fields, size_t nfields, char *err,
                                      size_t errlen)
{
    if (!path || (nsnap && (!h5 || !times || !counts)) || (nfields && !fields))
        return say(err, errlen, KHSPH_ERR_NULL_ARG, "NULL argument");
    for (size_t a = 0; a < nfields; a++)
        if (khsph_field_is_int(fields[a]) < 0 || fields[a] == KHSPH_FIELD_X ||
            fields[a] == KHSPH_FIELD_Y)
            return say(err, errlen, KHSPH_ERR_ARG,
                       "fields[%zu] = %d is not a field of the points' data (x and y are their "
                       "geometry)", a, (int)fields[a]);
    char tmp[4200];
    if (temp_name(path, tmp, sizeof tmp, 0))
        return say(err, errlen, KHSPH_ERR_ARG, "path too long: '%s'", path);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return say(err, errlen, KHSPH_ERR_IO, "cannot create '%s': %s", tmp, strerror(errno));
    fprintf(f, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
               "  <Grid Name=\"khsph\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for (size_t k = 0; k < nsnap; k++) {
        size_t n = counts[k];
        fprintf(f, "   <Grid Name=\"snapshot_%zu\" GridType=\"Uniform\">\n", k);
        fprintf(f, "    <Time Value=\"%.17g\"/>\n", times[k]);
        fprintf(f, "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
                   "NodesPerElement=\"1\"/>\n    <Geometry GeometryType=\"X_Y\">\n", n);
        for (int c = 0; c < 2; c++)
            fprintf(f, "     <DataItem Dimensions=\"%zu\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">%s:/%s</DataItem>\n", n, h5[k], c ? "y" : "x");
        fprintf(f, "    </Geometry>\n");
        for (size_t a = 0; a < nfields; a++) {
            const int is_int = khsph_field_is_int(fields[a]);
            const char *name = khsph_field_name(fields[a]);
            fprintf(f, "    <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                       "     <DataItem Dimensions=\"%zu\" NumberType=\"%s\" Precision=\"%d\" "
                       "Format=\"HDF\">%s:/%s</DataItem>\n    </Attribute>\n",
                    name, n, is_int ? "Int" : "Float", is_int ? 4 : 8, h5[k], name);
        }
        fprintf(f, "   </Grid>\n");
    }
    fprintf(f, "  </Grid>\n </Domain>\n</Xdmf>\n");
    if (ferror(f) | fclose(f)) {
        unlink(tmp);
        return say(err, errlen, KHSPH_ERR_IO, "cannot write '%s' (disk full or read-only?)", tmp);
    }
    return commit_file(tmp, path, err, errlen);
}

KHSPH_API int khsph_xdmf_write(const char *path, size_t nsnap, const char *const *h5,
                               const double *times, const size_t *counts, char *err,
                               size_t errlen)
{
    static const khsph_field fields[] = {KHSPH_FIELD_VX,       KHSPH_FIELD_VY,
                                         KHSPH_FIELD_DENSITY,  KHSPH_FIELD_PRESSURE,
                                         KHSPH_FIELD_MASS,     KHSPH_FIELD_PHASE,
                                         KHSPH_FIELD_ID};
    return khsph_xdmf_write_fields(path, nsnap, h5, times, counts, fields,
                                   sizeof fields / sizeof fields[0], err, errlen);
}

#ifdef KHSPH_HAVE_HDF5

/* HDF5 prints its error stack by default; silence it for the duration of one
 * call and restore the caller's setting afterwards. */
typedef struct quiet_h5 {
    H5E_auto2_t fn;
    void *data;
} quiet_h5;

static void h5_quiet(quiet_h5 *q)
{
    H5Eget_auto2(H5E_DEFAULT, &q->fn, &q->data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

static void h5_restore(const quiet_h5 *q) { H5Eset_auto2(H5E_DEFAULT, q->fn, q->data); }

static int attr_double(hid_t loc, const char *name, double v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(sp);
    return e < 0 ? -1 : 0;
}

static int attr_string(hid_t loc, const char *name, const char *v)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(v) + 1);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, t, v);
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(t);
    return e < 0 ? -1 : 0;
}

static int write_field(hid_t file, const char *name, const double *v, size_t n, int as_int)
{
    hsize_t dim = n;
    hid_t sp = H5Screate_simple(1, &dim, NULL);
    hid_t type = as_int ? H5T_STD_I32LE : H5T_IEEE_F64LE;
    hid_t d = H5Dcreate2(file, name, type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = -1;
    if (d >= 0) {
        /* HDF5 converts double to int32 on write; ids and phases are integral */
        e = H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
        H5Dclose(d);
    }
    H5Sclose(sp);
    return e < 0 ? -1 : 0;
}

/* Extra datasets and attributes of a checkpoint. */
typedef struct ckpt_extra {
    const double *ax, *ay, *psi;
    double c, p0_lift, dt_first, reflections;
    double source[KHSPH_P_COUNT_]; /* khsph_param_source of each parameter */
    const double *hist;            /* hist_n rows of KHSPH_HIST_COUNT_ */
    size_t hist_n;
    double since_sample, stop;
} ckpt_extra;

static int write_file(const khsph_snapshot *s, const char *path, const ckpt_extra *ex, char *err,
                      size_t errlen);
static void seal_image(unsigned char *seal, const void *image, size_t size);

KHSPH_API int khsph_snapshot_write(const khsph_snapshot *s, const char *path, char *err,
                                   size_t errlen)
{
    if (!s || !path)
        return say(err, errlen, KHSPH_ERR_NULL_ARG, "NULL argument");
    return write_file(s, path, NULL, err, errlen);
}

static int write_file(const khsph_snapshot *s, const char *path, const ckpt_extra *ex, char *err,
                      size_t errlen)
{
    if (!s->field[KHSPH_FIELD_X] || !s->field[KHSPH_FIELD_Y] || !s->field[KHSPH_FIELD_PHASE])
        return say(err, errlen, KHSPH_ERR_NODATA, "a snapshot needs the x, y and phase fields");
    char tmp[4200];
    if (temp_name(path, tmp, sizeof tmp, 1))
        return say(err, errlen, KHSPH_ERR_ARG, "path too long: '%s'", path);
    quiet_h5 q;
    h5_quiet(&q);
    /* The file is built in memory (core driver, no backing store) and its
     * image written by write_image(): every disk error is ours to report,
     * and HDF5 never holds a half-written file on disk. */
    /* A user block (ignored by HDF5) in front of the HDF5 data holds our
     * header: see seal_image() and check_seal(). */
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), fcpl = H5Pcreate(H5P_FILE_CREATE);
    hid_t file = fapl < 0 || fcpl < 0 || H5Pset_fapl_core(fapl, (size_t)1 << 20, 0) < 0 ||
                         H5Pset_userblock(fcpl, SEAL_SIZE) < 0
                     ? -1
                     : H5Fcreate(tmp, H5F_ACC_TRUNC, fcpl, fapl);
    if (fapl >= 0)
        H5Pclose(fapl);
    if (fcpl >= 0)
        H5Pclose(fcpl);
    if (file < 0) {
        h5_restore(&q);
        return say(err, errlen, KHSPH_ERR_NOMEM, "cannot create an HDF5 file image for '%s'",
                   path);
    }
    int bad = attr_string(file, "format", SNAP_FORMAT);
    bad |= attr_double(file, "format_version", SNAP_VERSION);
    bad |= attr_string(file, "library_version", KHSPH_VERSION_STRING);
    bad |= attr_double(file, "n", (double)s->n);
    bad |= attr_double(file, "time", s->t);
    bad |= attr_double(file, "tstar", s->tstar);
    bad |= attr_double(file, "step", (double)s->step);
    for (int p = 0; p < KHSPH_P_COUNT_; p++)
        if (s->has_param[p])
            bad |= attr_double(file, khsph_param_name((khsph_param)p), s->param[p]);
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++)
        if (s->field[f])
            bad |= write_field(file, khsph_field_name((khsph_field)f), s->field[f], s->n,
                               khsph_field_is_int((khsph_field)f));
    if (ex) {
        bad |= attr_double(file, "checkpoint", 1.0);
        bad |= attr_double(file, "sound_speed_used", ex->c);
        bad |= attr_double(file, "background_pressure_lift", ex->p0_lift);
        bad |= attr_double(file, "dt_first", ex->dt_first);
        bad |= attr_double(file, "wall_reflections", ex->reflections);
        bad |= write_field(file, "ckpt_ax", ex->ax, s->n, 0);
        bad |= write_field(file, "ckpt_ay", ex->ay, s->n, 0);
        bad |= write_field(file, "ckpt_psi", ex->psi, s->n, 0);
        bad |= write_field(file, "ckpt_param_source", ex->source, KHSPH_P_COUNT_, 1);
        bad |= attr_double(file, "history_columns", KHSPH_HIST_COUNT_);
        bad |= attr_double(file, "history_samples", (double)ex->hist_n);
        bad |= attr_double(file, "history_since_sample", ex->since_sample);
        bad |= attr_double(file, "stop_reason", ex->stop);
        if (ex->hist_n)
            bad |= write_field(file, "ckpt_history", ex->hist, ex->hist_n * KHSPH_HIST_COUNT_, 0);
    }
    void *image = NULL;
    ssize_t size = bad || H5Fflush(file, H5F_SCOPE_GLOBAL) < 0 ? -1
                                                                : H5Fget_file_image(file, NULL, 0);
    if (size > 0 && (image = malloc((size_t)size)) != NULL &&
        H5Fget_file_image(file, image, (size_t)size) != size)
        size = -1;
    bad |= H5Fclose(file) < 0;
    h5_restore(&q);
    if (bad || size <= 0 || !image) {
        free(image);
        return say(err, errlen, KHSPH_ERR_NOMEM, "cannot build the HDF5 image of '%s'", path);
    }
    unsigned char seal[SEAL_SIZE];
    seal_image(seal, image, (size_t)size);
    int rc = write_image(tmp, seal, SEAL_SIZE, image, (size_t)size, err, errlen);
    free(image);
    return rc ? rc : commit_file(tmp, path, err, errlen);
}

static int read_attr_double(hid_t file, const char *name, double *v)
{
    if (H5Aexists(file, name) <= 0)
        return -1;
    hid_t a = H5Aopen(file, name, H5P_DEFAULT);
    if (a < 0)
        return -1;
    hid_t sp = H5Aget_space(a);
    hid_t t = H5Aget_type(a);
    int ok = sp >= 0 && H5Sget_simple_extent_npoints(sp) == 1 && t >= 0 &&
             H5Tget_class(t) == H5T_FLOAT && H5Aread(a, H5T_NATIVE_DOUBLE, v) >= 0;
    if (t >= 0)
        H5Tclose(t);
    if (sp >= 0)
        H5Sclose(sp);
    H5Aclose(a);
    return ok ? 0 : -1;
}

static int read_attr_string(hid_t file, const char *name, char *buf, size_t len)
{
    if (H5Aexists(file, name) <= 0)
        return -1;
    hid_t a = H5Aopen(file, name, H5P_DEFAULT);
    if (a < 0)
        return -1;
    hid_t t = H5Aget_type(a);
    int ok = 0;
    if (t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t) &&
        H5Tget_size(t) < len) {
        memset(buf, 0, len);
        ok = H5Aread(a, t, buf) >= 0;
    }
    if (t >= 0)
        H5Tclose(t);
    H5Aclose(a);
    return ok ? 0 : -1;
}

static int read_snapshot(hid_t file, const char *path, khsph_snapshot **out, char *err,
                         size_t errlen)
{
    char fmt[64];
    double ver, nd, t, ts, st;
    if (read_attr_string(file, "format", fmt, sizeof fmt) || strcmp(fmt, SNAP_FORMAT) != 0)
        return say(err, errlen, KHSPH_ERR_FORMAT,
                   "'%s' is an HDF5 file but not a khsph snapshot (no format = \"%s\")", path,
                   SNAP_FORMAT);
    if (read_attr_double(file, "format_version", &ver) || ver != SNAP_VERSION)
        return say(err, errlen, KHSPH_ERR_FORMAT, "'%s': unsupported snapshot format_version",
                   path);
    if (read_attr_double(file, "n", &nd) || !(nd >= 1 && nd <= INT32_MAX) || nd != floor(nd) ||
        read_attr_double(file, "time", &t) || read_attr_double(file, "tstar", &ts) ||
        read_attr_double(file, "step", &st) || !isfinite(t) || !isfinite(ts) || !(st >= 0))
        return say(err, errlen, KHSPH_ERR_FORMAT,
                   "'%s': missing or invalid n, time, tstar or step attribute", path);
    khsph_snapshot *s;
    if (khsph_snapshot_new((size_t)nd, &s))
        return say(err, errlen, KHSPH_ERR_NOMEM, "out of memory");
    s->t = t;
    s->tstar = ts;
    s->step = (int64_t)st;
    for (int p = 0; p < KHSPH_P_COUNT_; p++)
        if (read_attr_double(file, khsph_param_name((khsph_param)p), &s->param[p]) == 0)
            s->has_param[p] = 1;
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++) {
        const char *name = khsph_field_name((khsph_field)f);
        if (H5Lexists(file, name, H5P_DEFAULT) <= 0)
            continue;
        hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
        hid_t sp = d >= 0 ? H5Dget_space(d) : -1;
        hid_t ty = d >= 0 ? H5Dget_type(d) : -1;
        int ok = sp >= 0 && ty >= 0 && H5Sget_simple_extent_ndims(sp) == 1 &&
                 (size_t)H5Sget_simple_extent_npoints(sp) == s->n &&
                 H5Tget_class(ty) == (khsph_field_is_int((khsph_field)f) ? H5T_INTEGER : H5T_FLOAT);
        if (ok && (s->field[f] = malloc(s->n * sizeof(double))) != NULL)
            ok = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s->field[f]) >= 0;
        else
            ok = 0;
        if (ty >= 0)
            H5Tclose(ty);
        if (sp >= 0)
            H5Sclose(sp);
        if (d >= 0)
            H5Dclose(d);
        size_t bad = ok ? first_bad((khsph_field)f, s->field[f], s->n) : 0;
        if (!ok || bad != s->n) {
            khsph_snapshot_free(s);
            if (!ok)
                return say(err, errlen, KHSPH_ERR_FORMAT,
                           "'%s': dataset '%s' is unreadable or not a 1-D %s array of %.0f values",
                           path, name, khsph_field_is_int((khsph_field)f) ? "integer" : "float",
                           nd);
            return say(err, errlen, KHSPH_ERR_FORMAT, "'%s': dataset '%s' has an invalid value "
                                                     "at index %zu", path, name, bad);
        }
    }
    if (!s->field[KHSPH_FIELD_X] || !s->field[KHSPH_FIELD_Y] || !s->field[KHSPH_FIELD_PHASE]) {
        khsph_snapshot_free(s);
        return say(err, errlen, KHSPH_ERR_FORMAT, "'%s': a snapshot needs x, y and phase", path);
    }
    *out = s;
    return KHSPH_OK;
}

/* The seal: the first SEAL_SIZE bytes of every file we write are HDF5's user
 * block, which HDF5 skips; we put there "khsph-seal v1\n", the length of
 * the file and a 64-bit FNV-1a hash of everything after the user block.
 * The reader checks it before HDF5 parses a single byte, so a truncated,
 * torn or corrupted file is refused by us, not handed to HDF5's parser
 * (fuzzing found HDF5 1.10.8 overflowing a heap buffer on a corrupted
 * attribute name). */
static uint64_t fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++)
        h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

/* The HDF5 image (which excludes the user block; its addresses count from
 * the end of it) gets the seal in front: the file is seal + image. */
static void seal_image(unsigned char *seal, const void *image, size_t size)
{
    memset(seal, 0, SEAL_SIZE);
    snprintf((char *)seal, SEAL_SIZE, "%s%zu %016llx\n", SEAL_MAGIC, size + SEAL_SIZE,
             (unsigned long long)fnv1a(image, size));
}

static int check_seal(const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return say(err, errlen, KHSPH_ERR_IO, "cannot read '%s': %s", path, strerror(errno));
    unsigned char head[SEAL_SIZE];
    size_t got = fread(head, 1, SEAL_SIZE, f);
    head[SEAL_SIZE - 1] = '\0';
    size_t size = 0;
    unsigned long long want = 0;
    if (got < SEAL_SIZE || memcmp(head, SEAL_MAGIC, strlen(SEAL_MAGIC)) != 0 ||
        sscanf((const char *)head + strlen(SEAL_MAGIC), "%zu %llx", &size, &want) != 2 ||
        size <= SEAL_SIZE) {
        fclose(f);
        return say(err, errlen, KHSPH_ERR_FORMAT,
                   "'%s' is not a khsph file (no khsph seal: another program's HDF5, or not "
                   "HDF5 at all)", path);
    }
    size_t rest = size - SEAL_SIZE;
    unsigned char *buf = malloc(rest + 1);
    if (!buf) {
        fclose(f);
        return say(err, errlen, KHSPH_ERR_NOMEM, "cannot allocate %zu bytes to check '%s'",
                   rest, path);
    }
    size_t n = fread(buf, 1, rest + 1, f);
    fclose(f);
    uint64_t h = n == rest ? fnv1a(buf, rest) : 0;
    free(buf);
    if (n != rest)
        return say(err, errlen, KHSPH_ERR_FORMAT, "'%s' is %s: %zu bytes where its seal says %zu",
                   path, n < rest ? "truncated" : "longer than written", n + SEAL_SIZE, size);
    if (h != (uint64_t)want)
        return say(err, errlen, KHSPH_ERR_FORMAT, "'%s' is corrupt (its content does not match "
                                                 "its checksum)", path);
    return KHSPH_OK;
}

/* Check a file's seal, open it with HDF5 (error stack silenced) and hand it
 * to fn; the one way every reader opens a file. */
typedef int (*sealed_fn)(hid_t file, const char *path, void *ctx, char *err, size_t errlen);

static int with_sealed_file(const char *path, sealed_fn fn, void *ctx, char *err, size_t errlen)
{
    int rc = check_seal(path, err, errlen);
    if (rc)
        return rc;
    quiet_h5 q;
    h5_quiet(&q);
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    rc = file < 0 ? say(err, errlen, KHSPH_ERR_FORMAT, "cannot open '%s' as HDF5", path)
                  : fn(file, path, ctx, err, errlen);
    if (file >= 0)
        H5Fclose(file);
    h5_restore(&q);
    return rc;
}

static int read_cb(hid_t file, const char *path, void *ctx, char *err, size_t errlen)
{
    return read_snapshot(file, path, ctx, err, errlen);
}

KHSPH_API int khsph_snapshot_read(const char *path, khsph_snapshot **out, char *err,
                                  size_t errlen)
{
    if (!path || !out)
        return say(err, errlen, KHSPH_ERR_NULL_ARG, "NULL argument");
    *out = NULL;
    return with_sealed_file(path, read_cb, out, err, errlen);
}

KHSPH_API int khsph_checkpoint_write(const khsph_system *sys, const char *path)
{
    if (!sys)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(sys);
    if (!path)
        return khsph__fail(sys, KHSPH_ERR_NULL_ARG, "NULL path");
    khsph_snapshot *s;
    int rc = khsph_snapshot_from_system(sys, &s);
    if (rc != KHSPH_OK)
        return rc;
    ckpt_extra ex = {sys->a.ax, sys->a.ay, sys->a.psi, sys->c, sys->p0_lift, sys->dt_first,
                     sys->reflections, {0}, sys->hist, sys->hist_n,
                     (double)sys->since_sample, sys->stop};
    for (int p = 0; p < KHSPH_P_COUNT_; p++)
        ex.source[p] = sys->source[p];
    rc = write_file(s, path, &ex, sys->msg, KHSPH__MSG_LEN);
    khsph_snapshot_free(s);
    return rc;
}

/* Read a 1-D float dataset of n values into dst. */
static int read_f64(hid_t file, const char *name, double *dst, size_t n)
{
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0)
        return -1;
    hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    if (d < 0)
        return -1;
    hid_t sp = H5Dget_space(d);
    int ok = sp >= 0 && H5Sget_simple_extent_ndims(sp) == 1 &&
             (size_t)H5Sget_simple_extent_npoints(sp) == n &&
             H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, dst) >= 0;
    if (sp >= 0)
        H5Sclose(sp);
    H5Dclose(d);
    for (size_t i = 0; ok && i < n; i++)
        ok = isfinite(dst[i]);
    return ok ? 0 : -1;
}

static int restore(khsph_system *sys, hid_t file, const char *path, char *err, size_t errlen)
{
    khsph_snapshot *s = NULL;
    int rc = read_snapshot(file, path, &s, err, errlen);
    if (rc)
        return rc;
    double flag, c, p0_lift, dt_first, reflections, hcols, hn, since, stop;
    const double *f[KHSPH_FIELD_COUNT_];
    const int is_ckpt = read_attr_double(file, "checkpoint", &flag) == 0;
    for (int p = 0; is_ckpt && p < KHSPH_P_COUNT_; p++)
        if (!s->has_param[p]) {
            khsph_snapshot_free(s);
            return say(err, errlen, KHSPH_ERR_FORMAT,
                       "'%s' is a checkpoint without parameter '%s' (written by another version "
                       "of libkhsph?); it cannot be restarted exactly",
                       path, khsph_param_name((khsph_param)p));
        }
    int complete = is_ckpt && read_attr_double(file, "sound_speed_used", &c) == 0 &&
                   read_attr_double(file, "background_pressure_lift", &p0_lift) == 0 &&
                   isfinite(p0_lift) &&
                   read_attr_double(file, "dt_first", &dt_first) == 0 &&
                   read_attr_double(file, "wall_reflections", &reflections) == 0 && c > 0.0 &&
                   reflections >= 0.0 &&
                   read_attr_double(file, "history_columns", &hcols) == 0 &&
                   read_attr_double(file, "history_samples", &hn) == 0 && hn >= 0 &&
                   hn == floor(hn) && hn < 1e12 &&
                   read_attr_double(file, "history_since_sample", &since) == 0 && since >= 0 &&
                   since == floor(since) &&
                   read_attr_double(file, "stop_reason", &stop) == 0 && stop >= 0 &&
                   stop <= KHSPH_STOP_SATURATED && stop == floor(stop);
    f[KHSPH_FIELD_DYE] = NULL; /* needed exactly when the run has the dye */
    for (int k = 0; complete && k < KHSPH_FIELD_COUNT_; k++)
        complete = k == KHSPH_FIELD_DYE ||
                   khsph_snapshot_field(s, (khsph_field)k, &f[k]) == KHSPH_OK;
    if (!complete) {
        khsph_snapshot_free(s);
        return say(err, errlen, KHSPH_ERR_FORMAT,
                   "'%s' is a snapshot, not a checkpoint (no checkpoint state)", path);
    }
    if (s->param[KHSPH_P_DYE] > 0.0 &&
        khsph_snapshot_field(s, KHSPH_FIELD_DYE, &f[KHSPH_FIELD_DYE]) != KHSPH_OK) {
        khsph_snapshot_free(s);
        return say(err, errlen, KHSPH_ERR_FORMAT,
                   "'%s' is a checkpoint of a run with the dye (dye = 1) but has no dye "
                   "dataset; it cannot be restarted", path);
    }
    if (hcols != KHSPH_HIST_COUNT_) { /* 12: libkhsph 0.2, before vertical_kinetic_energy */
        khsph_snapshot_free(s);
        return say(err, errlen, KHSPH_ERR_FORMAT,
                   "'%s': its history has %g columns, this libkhsph keeps %d (%s is new); a "
                   "checkpoint restarts with the libkhsph version that wrote it",
                   path, hcols, KHSPH_HIST_COUNT_,
                   khsph_history_column_name(KHSPH_HIST_COUNT_ - 1));
    }
    /* parameters and sources exactly as they were (valid when written) */
    double srcd[KHSPH_P_COUNT_];
    unsigned char src[KHSPH_P_COUNT_];
    if (read_f64(file, "ckpt_param_source", srcd, KHSPH_P_COUNT_)) {
        khsph_snapshot_free(s);
        return say(err, errlen, KHSPH_ERR_FORMAT, "'%s': the parameters' sources are missing or "
                   "invalid", path);
    }
    for (int p = 0; p < KHSPH_P_COUNT_; p++) {
        double lo, hi;
        khsph_param_info((khsph_param)p, NULL, &lo, &hi, NULL);
        if ((!(s->param[p] >= lo && s->param[p] <= hi) && p != KHSPH_P_RICHARDSON) ||
            !(srcd[p] >= 0 && srcd[p] <= KHSPH_SOURCE_DERIVED)) {
            khsph_snapshot_free(s);
            return say(err, errlen, KHSPH_ERR_FORMAT, "'%s': parameter %s = %g is out of range",
                       path, khsph_param_name((khsph_param)p), s->param[p]);
        }
        src[p] = (unsigned char)srcd[p];
    }
    const size_t nh = (size_t)hn;
    double *hist = malloc((nh ? nh : 1) * KHSPH_HIST_COUNT_ * sizeof *hist);
    if (!hist || (nh && read_f64(file, "ckpt_history", hist, nh * KHSPH_HIST_COUNT_))) {
        free(hist);
        khsph_snapshot_free(s);
        return say(err, errlen, hist ? KHSPH_ERR_FORMAT : KHSPH_ERR_NOMEM,
                   "'%s': the amplitude history is missing or invalid", path);
    }
    khsph__params_restore(sys, s->param, src);
    size_t n = s->n;
    rc = khsph__prepare(sys, n, 1.0);
    if (rc == KHSPH_OK && (rc = khsph__history_restore(sys, hist, nh)) != KHSPH_OK)
        khsph__free_state(sys);
    free(hist);
    if (rc) {
        khsph_snapshot_free(s);
        khsph__params_init(sys);
        return say(err, errlen, rc, "%s", khsph_errmsg(sys));
    }
    khsph__parts *A = &sys->a;
    if (read_f64(file, "ckpt_ax", A->ax, n) || read_f64(file, "ckpt_ay", A->ay, n) ||
        read_f64(file, "ckpt_psi", A->psi, n)) {
        khsph_snapshot_free(s);
        khsph__free_state(sys);
        khsph__history_free(sys);
        khsph__params_init(sys);
        return say(err, errlen, KHSPH_ERR_FORMAT, "'%s': checkpoint datasets are missing or "
                                                 "invalid", path);
    }
    sys->c = c;
    khsph__set_phase_sound(sys);
    sys->p0_lift = p0_lift;
    khsph__set_p0(sys);
    for (size_t i = 0; i < n; i++) {
        A->x[i] = f[KHSPH_FIELD_X][i];
        A->y[i] = f[KHSPH_FIELD_Y][i];
        A->vx[i] = f[KHSPH_FIELD_VX][i];
        A->vy[i] = f[KHSPH_FIELD_VY][i];
        A->rho[i] = f[KHSPH_FIELD_DENSITY][i];
        A->p[i] = f[KHSPH_FIELD_PRESSURE][i];
        A->m[i] = f[KHSPH_FIELD_MASS][i];
        A->phase[i] = (int32_t)f[KHSPH_FIELD_PHASE][i];
        A->id[i] = (int32_t)f[KHSPH_FIELD_ID][i];
        A->dye[i] = f[KHSPH_FIELD_DYE] ? f[KHSPH_FIELD_DYE][i] : 0.0;
    }
    sys->have_particles = 1;
    sys->t = s->t;
    sys->steps = s->step;
    sys->dt_first = dt_first;
    sys->reflections = reflections;
    sys->since_sample = (int64_t)since;
    sys->stop = (int)stop;
    sys->generation++;
    khsph_snapshot_free(s);
    return KHSPH_OK;
}

static int restore_cb(hid_t file, const char *path, void *ctx, char *err, size_t errlen)
{
    return restore(ctx, file, path, err, errlen);
}

KHSPH_API int khsph_restart(khsph_system *sys, const char *path)
{
    if (!sys)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(sys);
    if (!path)
        return khsph__fail(sys, KHSPH_ERR_NULL_ARG, "NULL path");
    if (sys->have_particles)
        return khsph__fail(sys, KHSPH_ERR_STAGE,
                           "the system already has particles; restart into a new system");
    return with_sealed_file(path, restore_cb, sys, sys->msg, KHSPH__MSG_LEN);
}

#else /* no HDF5 */

KHSPH_API int khsph_checkpoint_write(const khsph_system *sys, const char *path)
{
    (void)path;
    return sys ? khsph__fail(sys, KHSPH_ERR_UNSUPPORTED, "libkhsph was built without HDF5")
               : KHSPH_ERR_NULL_ARG;
}

KHSPH_API int khsph_restart(khsph_system *sys, const char *path)
{
    (void)path;
    return sys ? khsph__fail(sys, KHSPH_ERR_UNSUPPORTED, "libkhsph was built without HDF5")
               : KHSPH_ERR_NULL_ARG;
}

KHSPH_API int khsph_snapshot_write(const khsph_snapshot *s, const char *path, char *err,
                                   size_t errlen)
{
    (void)s, (void)path;
    return say(err, errlen, KHSPH_ERR_UNSUPPORTED, "libkhsph was built without HDF5");
}

KHSPH_API int khsph_snapshot_read(const char *path, khsph_snapshot **out, char *err,
                                  size_t errlen)
{
    (void)path;
    if (out)
        *out = NULL;
    return say(err, errlen, KHSPH_ERR_UNSUPPORTED, "libkhsph was built without HDF5");
}

#endif
