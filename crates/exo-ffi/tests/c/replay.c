/*
 * replay: a C program on the controller's C ABI (include/exo.h, the exo-ffi static library),
 * as firmware would use it. tests/c_replay.rs builds it with the system C compiler and runs it.
 *
 *   replay --build-id                 prints exo_build_id() of the library it links
 *   replay IMAGE TRACE OUT            replays TRACE through a controller built from IMAGE
 *
 * TRACE: records of 42 doubles of this machine (the test writes them): t, then the
 * exo_raw_frame's fields in order (joints 12, joint_rates 12, imu_angles 3, imu_rates 3,
 * foot_forces 2 x 4, seat_force, stamp, seat_force_fitted as 0 or 1).
 * OUT: per record 15 doubles: the status, the phase, the fallback, then the 12 torques u.
 * stdout: one line "ticks N max_us X mean_us Y", each tick timed around exo_step and passed
 * as the next call's last_tick_s (the deadline is 1 s: none overruns).
 * Exit status 0 on success; 1 with a message on stderr at the first unexpected code.
 */
/* clock_gettime under -std=c11. */
#define _POSIX_C_SOURCE 200809L

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "exo.h"

#define RECORD 42
#define OUT_RECORD 15

static int fail(const char *what, exo_status s) {
    fprintf(stderr, "replay: %s: %s (%d)\n", what, exo_status_name(s), (int)s);
    return 1;
}

static int expect(const char *what, exo_status got, exo_status want) {
    if (got == want) {
        return 0;
    }
    fprintf(stderr, "replay: %s: %s, expected %s\n", what, exo_status_name(got), exo_status_name(want));
    return 1;
}

static unsigned char *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return NULL;
    }
    unsigned char *bytes = NULL;
    size_t cap = 0;
    *len = 0;
    for (;;) {
        if (*len == cap) {
            cap = cap ? 2 * cap : 1 << 16;
            unsigned char *grown = realloc(bytes, cap);
            if (grown == NULL) {
                free(bytes);
                fclose(f);
                return NULL;
            }
            bytes = grown;
        }
        size_t n = fread(bytes + *len, 1, cap - *len, f);
        *len += n;
        if (n == 0) {
            break;
        }
    }
    fclose(f);
    return bytes;
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void frame_of(const double *r, exo_raw_frame *f) {
    memcpy(f->joints, r + 1, sizeof f->joints);
    memcpy(f->joint_rates, r + 13, sizeof f->joint_rates);
    memcpy(f->imu_angles, r + 25, sizeof f->imu_angles);
    memcpy(f->imu_rates, r + 28, sizeof f->imu_rates);
    memcpy(f->foot_forces, r + 31, sizeof f->foot_forces);
    f->seat_force = r[39];
    f->stamp = r[40];
    f->seat_force_fitted = r[41] != 0.0;
}

int main(int argc, char **argv) {
    if (argc == 2 && strcmp(argv[1], "--build-id") == 0) {
        printf("%" PRIu64 "\n", exo_build_id());
        return 0;
    }
    if (argc != 4) {
        fprintf(stderr, "usage: replay --build-id | replay IMAGE TRACE OUT\n");
        return 2;
    }
    size_t image_len = 0, trace_len = 0;
    unsigned char *image = read_file(argv[1], &image_len);
    unsigned char *trace = read_file(argv[2], &trace_len);
    FILE *out = fopen(argv[3], "wb");
    if (image == NULL || trace == NULL || out == NULL || trace_len % (RECORD * sizeof(double)) != 0) {
        fprintf(stderr, "replay: cannot read %s and %s or write %s\n", argv[1], argv[2], argv[3]);
        return 1;
    }
    size_t size = exo_controller_size(), align = exo_controller_align();
    if (size > EXO_CONTROLLER_SIZE_MAX || align > EXO_CONTROLLER_ALIGN_MAX) {
        fprintf(stderr, "replay: controller %zu bytes aligned to %zu exceeds the header's maxima\n", size, align);
        return 1;
    }
    exo_controller *ctrl = aligned_alloc(align, (size + align - 1) / align * align);
    if (ctrl == NULL) {
        return 1;
    }
    /* The misuse codes first: nothing is built. */
    if (expect("init, no buffer", exo_init(NULL, size, image, image_len, 1.0), EXO_ERR_NULL_POINTER) ||
        expect("init, a byte short", exo_init(ctrl, size - 1, image, image_len, 1.0), EXO_ERR_BUFFER_TOO_SMALL) ||
        expect("init, no deadline", exo_init(ctrl, size, image, image_len, 0.0), EXO_ERR_BAD_ARGUMENT)) {
        return 1;
    }
    exo_status s = exo_init(ctrl, size, image, image_len, 1.0);
    if (s != EXO_OK) {
        return fail("init", s);
    }
    size_t ticks = trace_len / (RECORD * sizeof(double));
    const double *records = (const double *)(const void *)trace;
    double last_tick_s = 0.0, max_s = 0.0, sum_s = 0.0;
    exo_command cmd;
    for (size_t i = 0; i < ticks; i++) {
        const double *r = records + i * RECORD;
        exo_raw_frame frame;
        frame_of(r, &frame);
        double t0 = now_s();
        s = exo_step(ctrl, &frame, r[0], last_tick_s, &cmd);
        last_tick_s = now_s() - t0;
        max_s = last_tick_s > max_s ? last_tick_s : max_s;
        sum_s += last_tick_s;
        if (s <= EXO_ERR_NULL_POINTER && s >= EXO_ERR_NOT_INITIALISED) {
            return fail("step", s);
        }
        double o[OUT_RECORD] = {(double)s, (double)cmd.phase, (double)cmd.fallback};
        memcpy(o + 3, cmd.u, sizeof cmd.u);
        if (fwrite(o, sizeof o, 1, out) != 1) {
            return 1;
        }
    }
    if (expect("drop", exo_drop(ctrl), EXO_OK) || expect("drop twice", exo_drop(ctrl), EXO_ERR_NOT_INITIALISED) ||
        expect("step after drop", exo_step(ctrl, &(exo_raw_frame){0}, 0.0, 0.0, &cmd), EXO_ERR_NOT_INITIALISED)) {
        return 1;
    }
    printf("ticks %zu max_us %.1f mean_us %.1f\n", ticks, 1e6 * max_s, ticks ? 1e6 * sum_s / (double)ticks : 0.0);
    fclose(out);
    free(ctrl);
    free(image);
    free(trace);
    return 0;
}
