/* fuzz.h - what the libFuzzer targets of tests/fuzz share: typed values
 * read from the input bytes, the invariant check, and (with -DFUZZ_REPLAY)
 * a main() that replays the committed corpus and the crash regressions, so
 * that `make test` runs every kept input in every build (gcc and clang,
 * double and float, sanitizers).
 *
 * The invariants every target checks are the contract of the core: a call
 * returns a status of the enum; with POE_OK every output value is written
 * and finite; never a crash, a hang or undefined behaviour (the fuzz build
 * has AddressSanitizer and UBSan). A broken invariant aborts under
 * libFuzzer (a crash, saved as an input) and counts as a failure in the
 * replay. */
#ifndef POE_FUZZ_H
#define POE_FUZZ_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "poe/poe.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The unread part of the input. Reading past its end gives zeros, so that
 * every input, however short, decodes to something. */
typedef struct fz {
    const uint8_t *p;
    size_t n;
} fz;

static inline unsigned fz_u8(fz *f)
{
    if (!f->n)
        return 0;
    --f->n;
    return *f->p++;
}

static inline unsigned fz_u16(fz *f)
{
    const unsigned lo = fz_u8(f);
    return lo | fz_u8(f) << 8;
}

static inline double fz_f64(fz *f)
{
    uint8_t b[8] = {0};
    double x;
    size_t k;
    for (k = 0; k < 8; ++k)
        b[k] = (uint8_t)fz_u8(f);
    memcpy(&x, b, sizeof x);
    return x;
}

/* A double as poe_real; in a float build, values beyond FLT_MAX become
 * +-INFINITY explicitly (an out-of-range conversion is undefined in C). */
static inline poe_real fz_real_of(double x)
{
#ifdef POE_FLOAT
    if (x > FLT_MAX)
        return (poe_real)INFINITY;
    if (x < -FLT_MAX)
        return (poe_real)-INFINITY;
#endif
    return (poe_real)x;
}

/* A number for an input of typical size `scale`: mostly small multiples of
 * it, sometimes the values that break numerical code (signed zeros, the
 * limits of the type, NaN, infinities, angles at and near pi), sometimes
 * any double at all. */
static inline poe_real fz_real(fz *f, double scale)
{
    static const double special[] = {
        0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-300, -1e-300, 5e-324, 1e-30, 1e-12, 1e-7,
        1e7, 1e30, 1e300, -1e300, DBL_MAX, -DBL_MAX, FLT_MAX, FLT_MIN, DBL_MIN,
        3.14159265358979323846, -3.14159265358979323846, 3.1415926535897931,
        3.14159265358979, 3.1415925, 1.5707963267948966, 6.283185307179586, 1e-8, 1e8,
    };
    const unsigned kind = fz_u8(f);
    if (kind < 160) /* a small multiple of the scale, of 1/32 steps */
        return fz_real_of(scale * ((int)fz_u8(f) - 128) / 32.0);
    if (kind < 200)
        return fz_real_of(special[fz_u8(f) % (sizeof special / sizeof special[0])]);
    if (kind < 220)
        return (poe_real)(kind & 1 ? NAN : (kind & 2 ? INFINITY : -INFINITY));
    return fz_real_of(fz_f64(f));
}

/* Fills x[0..count) with fz_real values. */
static inline void fz_fill(fz *f, poe_real *x, int count, double scale)
{
    int k;
    for (k = 0; k < count; ++k)
        x[k] = fz_real(f, scale);
}

/* Sets x[0..count) to NaN: an output the call must overwrite. */
static inline void fz_poison(poe_real *x, int count)
{
    int k;
    for (k = 0; k < count; ++k)
        x[k] = (poe_real)NAN;
}

static inline int fz_finite(const poe_real *x, int count)
{
    int k;
    for (k = 0; k < count; ++k)
        if (!isfinite(x[k]))
            return 0;
    return 1;
}

#ifdef FUZZ_REPLAY
static int fuzz_broken; /* invariants broken by the current input */
#define FUZZ_CHECK(cond, what)                                                    \
    do {                                                                          \
        if (!(cond)) {                                                            \
            printf("FAIL: %s:%d: %s (%s)\n", __FILE__, __LINE__, what, #cond);    \
            ++fuzz_broken;                                                        \
        }                                                                         \
    } while (0)
#else
#define FUZZ_CHECK(cond, what)                                                    \
    do {                                                                          \
        if (!(cond)) {                                                            \
            fprintf(stderr, "%s:%d: invariant broken: %s (%s)\n", __FILE__,       \
                    __LINE__, what, #cond);                                       \
            abort();                                                              \
        }                                                                         \
    } while (0)
#endif

/* A status of the enum, and POE_OK only with finite outputs. */
#define FUZZ_STATUS(st, what) \
    FUZZ_CHECK((int)(st) >= 0 && (int)(st) < POE_STATUS_COUNT, what ": status out of the enum")
#define FUZZ_OK_FINITE(st, x, count, what)                                         \
    do {                                                                           \
        FUZZ_STATUS(st, what);                                                     \
        FUZZ_CHECK((st) != POE_OK || fz_finite((x), (count)), what ": POE_OK with " \
                   "an output not finite or not written");                         \
    } while (0)

#ifdef FUZZ_REPLAY
/* main(): replays every file of the directories FUZZ_DIRS (a string of
 * space-separated paths relative to the repository root, where make runs
 * the tests), or of the files and directories given as arguments. */
#include <dirent.h>

static int replay_file(const char *path, int *passed, int *failed)
{
    static uint8_t buf[1 << 20];
    FILE *fp = fopen(path, "rb");
    size_t len;
    if (!fp)
        return 0;
    len = fread(buf, 1, sizeof buf, fp);
    fclose(fp);
    fuzz_broken = 0;
    LLVMFuzzerTestOneInput(buf, len);
    if (fuzz_broken) {
        printf("FAIL: %s: %d invariant(s) broken\n", path, fuzz_broken);
        ++*failed;
    } else {
        ++*passed;
    }
    return 1;
}

static int replay_path(const char *path, int *passed, int *failed)
{
    DIR *dir = opendir(path);
    struct dirent *e;
    int found = 0;
    if (!dir)
        return replay_file(path, passed, failed);
    while ((e = readdir(dir)) != NULL) {
        char full[4096];
        if (e->d_name[0] == '.')
            continue;
        snprintf(full, sizeof full, "%s/%s", path, e->d_name);
        found += replay_file(full, passed, failed);
    }
    closedir(dir);
    return found + 1;
}

int main(int argc, char **argv)
{
    int passed = 0, failed = 0, k;
    if (argc > 1) {
        for (k = 1; k < argc; ++k)
            if (!replay_path(argv[k], &passed, &failed))
                printf("FAIL: %s: cannot read it\n", argv[k]), ++failed;
    } else {
        char dirs[] = FUZZ_DIRS, *d = strtok(dirs, " ");
        for (; d; d = strtok(NULL, " "))
            if (!replay_path(d, &passed, &failed))
                printf("FAIL: %s: no such directory (run from the repository root)\n", d),
                    ++failed;
    }
    if (passed + failed == 0)
        printf("FAIL: no input replayed\n"), ++failed;
    printf("%s: %d passed, %d failed\n", FUZZ_NAME, passed, failed);
    return failed != 0;
}
#endif

#endif
